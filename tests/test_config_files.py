"""The shipped params files agree with the code and are accepted as they are."""

from pathlib import Path

import pytest
import yaml

CONFIG = Path(__file__).resolve().parents[1] / 'config'


def params(node):
    return yaml.safe_load((CONFIG / f'{node}.yaml').read_text())[node]['ros__parameters']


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
    from sernn_experiment.scenario import load_scenario
    scenario = load_scenario(name)
    assert scenario.duration > 0 and scenario.reference['joints']
