"""Regenerate config/loq_controller.yaml from the controller's 'default' preset.

The YAML lists the node's own parameters and the controller parameters a user
typically sets; everything else (the start-up measures) comes from the preset.
tests/test_config_files.py checks that the file agrees with the code.
Run: source scripts/ros_env.sh && python scripts/write_controller_config.py
"""

from pathlib import Path

import yaml

from loq_controller.controller import ControllerConfig

LISTED = ('mode', 'n_joints', 'Ts', 'q0', 'activation_a', 'activation_b', 'position_source',
          'Q', 'R', 'rho', 'torque_limit', 'pd_kp', 'pd_kd', 'pd_ki', 'ct_kp', 'ct_kd')

HEADER = """\
# Parameters of the loq_controller node (written by scripts/write_controller_config.py
# from the 'default' preset; every parameter: loq_controller/controller.py ControllerConfig).
# Start: ros_ws/install/loq_controller/lib/loq_controller/loq_controller \\
#            --ros-args --params-file config/loq_controller.yaml
loq_controller:
  ros__parameters:
    use_sim_time: true
    preset: default              # default | thesis (the pure law of eq. 7.4, every extension off)
    # The start-up measures (startup, supervisor, dither, torque_rate_limit, ...) take
    # their values from the preset; set any of them here to override it.
    reference_file: ''           # YAML with a 'reference:' mapping (a scenario file); '' = hold q0
    snapshot_timeout: 5.0        # [s wall] wait for the snapshot of the current sample
    max_snapshot_age: 10         # [samples] oldest snapshot used when the current one is late
    oracle_sim_params_file: ''   # mode computed_torque: the puma_sim params file
    statistics_file: ''          # if set: messages published per topic, JSON, written at exit
    diagnostics_period: 1.0      # [s, node clock]
"""


def main():
    values = ControllerConfig.from_dict({}, preset='default').to_dict()
    lines = [HEADER.rstrip('\n')]
    for key in LISTED:
        value = values[key]
        if isinstance(value, list):
            value = [float(v) for v in value]
        text = yaml.safe_dump({key: value}, default_flow_style=True).strip()[1:-1]
        lines.append('    ' + text)
    path = Path(__file__).resolve().parents[1] / 'config' / 'loq_controller.yaml'
    path.write_text('\n'.join(lines) + '\n')
    print(f'wrote {path}')


if __name__ == '__main__':
    main()
