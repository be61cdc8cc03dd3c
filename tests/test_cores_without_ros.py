"""The numerical cores import and run without any ROS environment (a notebook's view).

A subprocess with a clean environment (only PYTHONPATH to the package sources,
the venv's python; no AMENT_PREFIX_PATH, no sourced workspace) builds the
identifier from a preset and steps it, computes a controller torque and steps
the simulator; its numbers must equal those of this (sourced) process, and it
must not have imported rclpy.
"""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ('sernn_node_common', 'sernn_ident', 'loq_controller', 'puma_sim', 'sernn_experiment')

SCRIPT = '''
import json, sys
import numpy as np
from sernn_ident.config import load_preset
from sernn_ident.guarded_step import GuardedIdentifier
from sernn_ident.network import build_network
from sernn_ident.weights import initial_weights
from loq_controller.controller import ControllerConfig, LoqController
from loq_controller.references import Reference
from puma_sim.simulator import ArmSimulator, SimulatorConfig

config = load_preset('recommended').replace(network='single_layer')
net = build_network(3, 3, config=config,
                    initial_weights=initial_weights('random', 3, seed=4, scale=0.1))
identifier = GuardedIdentifier(net, 1e6, 1e12)
sim = ArmSimulator(SimulatorConfig.from_dict({'noise_seed': 2}))
ctrl_config = ControllerConfig.from_dict({})
ctrl = LoqController(ctrl_config, Reference.from_dict(
    {'joints': [{'profile': 'sinusoid', 'amplitude': 0.2, 'frequency': 0.5}] * 3},
    ctrl_config.q0))
torques = []
for k in range(30):
    identifier.step(sim.measured_velocity, sim.applied_effort if k else None)
    u = ctrl.compute(k, sim.measured_velocity, identifier.snapshot())
    sim.step(u)
    torques.append(u.tolist())
print(json.dumps({'torques': torques, 'q': sim.q.tolist(), 'A': net.weights['A'].tolist(),
                  'rclpy': 'rclpy' in sys.modules}))
'''


def run_cores(env):
    result = subprocess.run([sys.executable, '-c', SCRIPT], env=env, cwd='/',
                            capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return json.loads(result.stdout)


@pytest.mark.parametrize('with_root', [False, True], ids=['no SERNN_ROS_ROOT', 'SERNN_ROS_ROOT'])
def test_cores_run_in_a_clean_environment_with_the_same_numbers(with_root):
    env = {'PYTHONPATH': ':'.join(str(ROOT / 'ros_ws' / 'src' / p) for p in PACKAGES)}
    # the floating-point kernel choice of scripts/ros_env.sh (not ROS): the same numbers
    # need the same kernels on both sides
    env.update({k: os.environ[k] for k in ('NPY_DISABLE_CPU_FEATURES', 'OPENBLAS_CORETYPE')
                if k in os.environ})
    if with_root:
        env['SERNN_ROS_ROOT'] = str(ROOT)
    clean = run_cores(env)
    namespace = {}
    exec(SCRIPT.replace('print(json.dumps(', 'result = (('), namespace)
    sourced = namespace['result']
    assert not clean['rclpy']
    assert clean['torques'] == sourced['torques'] and clean['q'] == sourced['q']
    assert clean['A'] == sourced['A']
    assert max(abs(x) for row in clean['torques'] for x in row) > 0.0
