"""The shipped params files agree with the code and are accepted as they are."""

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / 'config'


def _writer():
    spec = importlib.util.spec_from_file_location(
        'write_node_configs', ROOT / 'scripts' / 'write_node_configs.py')
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.parametrize('name', ['puma_sim.yaml', 'sernn_ident.yaml', 'loq_controller.yaml'])
def test_shipped_file_is_what_the_tables_write(name):
    """A table default changed in code without rerunning scripts/write_node_configs.py fails."""
    assert (CONFIG / name).read_text() == _writer().CONFIGS[name]()


def _table_defaults(node):
    if node == 'puma_sim':
        from puma_sim.config import parameter_specs
        from sernn_node_common.parameter_table import STATISTICS_FILE, check_value
        return {s.name: check_value(s, s.default, 3)
                for s in [*parameter_specs('puma3'), STATISTICS_FILE]}
    if node == 'sernn_ident':
        from sernn_ident.node_parameters import DEFAULTS
        return dict(DEFAULTS)
    from loq_controller.controller import ControllerConfig
    from loq_controller.parameters import NODE_PARAMETERS
    defaults = ControllerConfig.from_dict({}, preset='default').to_dict()
    defaults.update({s.name: s.default for s in NODE_PARAMETERS})
    return defaults


@pytest.mark.parametrize('node', ['puma_sim', 'sernn_ident', 'loq_controller'])
def test_every_listed_value_is_the_node_default(node):
    """One set of defaults: the params file says what the node does without it."""
    listed = params(node)
    defaults = _table_defaults(node)
    assert set(listed) - {'use_sim_time'} <= set(defaults), set(listed) - set(defaults)
    for key, value in listed.items():
        if key != 'use_sim_time':
            np.testing.assert_array_equal(np.asarray(value), np.asarray(defaults[key]), key)


def test_scenario_identifier_defaults_are_the_node_defaults():
    from sernn_experiment.scenario import Scenario
    from sernn_ident.node_parameters import DEFAULTS
    d = yaml.safe_load((CONFIG / 'scenarios' / 'thesis_7_4_1.yaml').read_text())
    del d['identifier']
    ident = Scenario.from_dict(d).identifier
    for key in ('preset', 'initial_weights', 'initial_weights_scale', 'weight_limit',
                'covariance_trace_limit'):
        assert ident[key] == DEFAULTS[key], key
    assert ident['overrides'] == yaml.safe_load(DEFAULTS['preset_overrides'])


def params(node):
    return yaml.safe_load((CONFIG / f'{node}.yaml').read_text())['/**']['ros__parameters']


def test_controller_file_lists_the_default_preset_values():
    """A stale config/loq_controller.yaml (tuning changed in code) fails here."""
    from loq_controller.controller import ControllerConfig
    listed = params('loq_controller')
    defaults = ControllerConfig.from_dict({}, preset=listed['preset']).to_dict()
    for key, value in listed.items():
        if key in defaults:
            assert value == defaults[key], (key, value, defaults[key])
    assert set(defaults) & set(listed) >= {'Q', 'R', 'rho', 'torque_limit', 'mode'}


def test_identifier_file_builds_a_single_layer_net_from_its_preset():
    from sernn_ident.config import load_preset
    listed = params('sernn_ident')
    config = load_preset(listed['preset']).replace(**yaml.safe_load(listed['preset_overrides']))
    assert config.network == 'single_layer'        # what the LOQ law needs (eq. 7.2)


def test_sim_file_is_a_valid_simulator_configuration():
    from puma_sim.config import SimulatorConfig
    from puma_sim.node import NODE_ONLY_PARAMETERS
    listed = params('puma_sim')
    config = SimulatorConfig.from_dict(
        {k: v for k, v in listed.items() if k not in NODE_ONLY_PARAMETERS})
    assert config.mode == 'lockstep'


@pytest.mark.parametrize('name', sorted(p.stem for p in (CONFIG / 'scenarios').glob('*.yaml')))
def test_every_scenario_loads(name):
    from puma_sim.urdf_arm import EXAMPLE_ROBOTS, example_robots_installed
    from sernn_experiment.scenario import load_scenario
    arm = (yaml.safe_load((CONFIG / 'scenarios' / f'{name}.yaml').read_text()).get('sim')
           or {}).get('arm_model')
    if arm in EXAMPLE_ROBOTS and not example_robots_installed():
        pytest.skip(f'arm {arm}: example-robot-data not installed (requirements/arms.txt)')
    scenario = load_scenario(name)
    assert scenario.duration > 0 and scenario.reference['joints']
