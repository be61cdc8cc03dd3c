# The README's two commands: `make demo` and `make test`.
# Both create (or reuse) .venv from pinned PyPI wheels, build ros_ws with
# colcon, then run. A second run reuses what is built.
SHELL := /bin/bash
.SHELLFLAGS := -eo pipefail -c
PYTHON ?= python3
VENV ?= .venv
REQS := requirements/requirements.txt requirements/constraints.txt
STAMP := $(VENV)/.installed
# The optional robots' URDFs (example-robot-data, about 130 MB): `make test` installs
# them so that the UR5 / Panda tests run (ARMS=0 leaves them out: those tests skip);
# `make demo` does not need them.
ARMS ?= 1
ARMS_STAMP := $(VENV)/.arms-installed

.PHONY: all venv arms build demo test bench clean

all: build

venv: $(STAMP)

$(STAMP): $(REQS)
	@echo "[setup] creating $(VENV) and installing pinned dependencies"
	@test -x $(VENV)/bin/python || $(PYTHON) -m venv $(VENV)
	$(VENV)/bin/python -m pip install --disable-pip-version-check -q \
	    -r requirements/requirements.txt -c requirements/constraints.txt 2>&1 \
	    | { grep -v "^WARNING: Location .* is ignored" || true; }
	@touch $@

# --no-deps: its declared dependencies (cmeel, jrl-cmakemodules) are build-time CMake
# modules, not needed to read the URDFs (requirements/arms.txt)
arms: $(ARMS_STAMP)

$(ARMS_STAMP): requirements/arms.txt | $(STAMP)
	@echo "[setup] installing the example-robot-data URDFs (requirements/arms.txt, for make test)"
	$(VENV)/bin/python -m pip install --disable-pip-version-check -q --no-deps \
	    -r requirements/arms.txt
	@touch $@

build: venv
	@bash scripts/build_ws.sh

demo: build
	@bash scripts/run_demo.sh

test: build $(if $(filter 1,$(ARMS)),arms)
	@bash scripts/run_tests.sh $(PYTEST_ARGS)

# Benchmarks (tables on the terminal): per-step cost of the identifier and the arm.
bench: build
	@source scripts/ros_env.sh && sernn-bench timing && puma-sim-bench

clean:
	rm -rf ros_ws/build ros_ws/install ros_ws/log
