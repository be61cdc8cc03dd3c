"""Regenerate config/{puma_sim,sernn_ident,loq_controller}.yaml from the nodes' tables.

Each file lists the node's parameters with their defaults and descriptions,
from the one parameter table of each node (puma_sim.config.parameter_specs,
sernn_ident.node_parameters.PARAMETERS, loq_controller.parameters).  The
controller's file lists its node parameters and the controller parameters a
user typically sets; the others (the start-up measures) come from the preset.
tests/test_config_files.py checks that the shipped files are what this writes.
Run: source scripts/ros_env.sh && python scripts/write_node_configs.py
"""

import textwrap
from pathlib import Path

import numpy as np
import yaml

CONFIG = Path(__file__).resolve().parents[1] / 'config'

#: Controller parameters listed in config/loq_controller.yaml (the rest: the preset's).
CONTROLLER_LISTED = ('mode', 'n_joints', 'Ts', 'q0', 'activation_a', 'activation_b',
                     'position_source', 'Q', 'R', 'rho', 'torque_limit', 'pd_kp', 'pd_kd',
                     'pd_ki', 'ct_kp', 'ct_kd', 'startup_law', 'probe_velocity_step',
                     'dither_amplitude', 'dither_velocity')


def _value(value):
    if isinstance(value, np.ndarray):
        value = value.tolist()
    if isinstance(value, (list, tuple)):
        value = [float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else v
                 for v in value]
    return yaml.safe_dump({'x': value}, default_flow_style=True, width=1000).strip()[4:-1]


def _lines(specs, values):
    lines = []
    for spec in specs:
        for text in textwrap.wrap(spec.description, 88):
            lines.append(f'    # {text}')
        lines.append(f'    {spec.name}: {_value(values[spec.name])}')
    return lines


def _document(node, header, lines):
    # '/**:' so that the file applies under any namespace (-r __ns:=/arm1, launch files)
    return '\n'.join([*(f'# {h}' for h in header), '/**:', '  ros__parameters:',
                      *lines]) + '\n'


def _run_line(node):
    return (f'Start: ros_ws/install/{node}/lib/{node}/{node} --ros-args --params-file '
            f'config/{node}.yaml')


def sim_config():
    from puma_sim.config import parameter_specs
    from sernn_node_common.parameter_table import STATISTICS_FILE
    specs = [*parameter_specs('puma3'), STATISTICS_FILE]
    values = {spec.name: spec.default for spec in specs}
    values.update(initial_position=[0.0] * 3, initial_velocity=[0.0] * 3,
                  viscous_friction=[0.0] * 3, coulomb_friction=[0.0] * 3,
                  disturbance_torque=[0.0] * 3, actuator_bandwidth=[20.0] * 3,
                  actuator_rate_limit=[0.0] * 3)
    header = ['Defaults of the puma_sim node (the simulated PUMA arm), written by',
              'scripts/write_node_configs.py from puma_sim/config.py parameter_specs().',
              _run_line('puma_sim')]
    return _document('puma_sim', header, _lines(specs, values))


def identifier_config():
    from sernn_ident.node_parameters import DEFAULTS, PARAMETERS
    header = ['Parameters of the sernn_ident node (identifier of the arm\'s joint velocities),',
              'written by scripts/write_node_configs.py from sernn_ident/node_parameters.py.',
              'The defaults are the closed-loop identifier of the scenarios, with its signal',
              'scaling auto (any arm, any units; the thesis scenarios keep scaling none). The',
              "thesis's printed reading is preset_overrides '{network: single_layer}' (MRLS,",
              'gamma_min 0.7): with the pure law it diverged in every run measured.',
              _run_line('sernn_ident')]
    return _document('sernn_ident', header,
                     ['    use_sim_time: true', *_lines(PARAMETERS, DEFAULTS)])


def controller_config():
    from loq_controller.controller import ControllerConfig
    from loq_controller.parameters import CONFIG_PARAMETERS, NODE_PARAMETERS
    values = ControllerConfig.from_dict({}, preset='default').to_dict()
    values.update({spec.name: spec.default for spec in NODE_PARAMETERS})
    listed = [spec for spec in CONFIG_PARAMETERS if spec.name in CONTROLLER_LISTED]
    header = ['Parameters of the loq_controller node, written by scripts/write_node_configs.py',
              "from loq_controller/parameters.py and the 'default' preset: nothing per arm",
              'but n_joints, torque_limit and q0 (the start-up, safe law and dither come from',
              "the controller's own measurements; docs/results/arms.md). The other start-up",
              'measures (startup, supervisor, torque_rate_limit, ...) take their values from',
              'the preset; set any of them here to override it. The thesis scenarios use',
              'preset puma3 (the start-up PD tuned by hand for the PUMA 3).',
              _run_line('loq_controller')]
    return _document('loq_controller', header,
                     ['    use_sim_time: true', *_lines(NODE_PARAMETERS, values),
                      *_lines(listed, values)])


#: file name -> the function that writes its text
CONFIGS = {'puma_sim.yaml': sim_config, 'sernn_ident.yaml': identifier_config,
           'loq_controller.yaml': controller_config}


def main():
    for name, text in CONFIGS.items():
        (CONFIG / name).write_text(text())
        print(f'wrote {CONFIG / name}')


if __name__ == '__main__':
    main()
