# The README's two commands: `make demo` and `make test`.
# Both create (or reuse) .venv from pinned PyPI wheels, build ros_ws with
# colcon, then run. A second run reuses what is built.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
PYTHON ?= python3
VENV ?= .venv
REQS := requirements/requirements.txt requirements/constraints.txt
STAMP := $(VENV)/.installed

.PHONY: all venv build demo test bench clean

all: build

venv: $(STAMP)

$(STAMP): $(REQS)
	@echo "[setup] creating $(VENV) and installing pinned dependencies"
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --disable-pip-version-check -q \
	    -r requirements/requirements.txt -c requirements/constraints.txt 2>&1 \
	    | { grep -v "^WARNING: Location .* is ignored" || true; }
	@touch $@

build: venv
	@bash scripts/build_ws.sh

demo: build
	@bash scripts/run_demo.sh

test: build
	@bash scripts/run_tests.sh $(PYTEST_ARGS)

# Benchmarks (tables on the terminal): per-step cost of the identifier and the arm.
bench: build
	@source scripts/ros_env.sh && sernn-bench timing && puma-sim-bench

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log
