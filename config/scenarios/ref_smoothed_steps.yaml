# Smoothed steps: level changes done as 0.6 s minimum-jerk transitions
# (0.75 s for joint 1; peak speed 1.875 |dq| / T <= 1.9 rad/s), 7.4.2 conditions.
name: ref_smoothed_steps
description: smoothed steps, noise 0.01, payload 2.3 kg at 3 s
duration: 20.0
seed: 1
sim:
  initial_position: [0.0, 0.0, 0.0]
  velocity_noise_variance: 0.01
  payload_mass: 2.3
  payload_pickup_time: 3.0
identifier:
  preset: thesis_proposed
  overrides: {network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged}
  y_des: reference
controller:
  preset: puma3          # the start-up PD tuned by hand for this arm (the default: none)
reference:
  name: smoothed_steps
  joints:
    - {profile: smoothed_steps, transition: 0.75, levels: [[0.5, 0.5], [2.5, -0.1], [4.5, 0.4], [7.0, -0.2], [9.5, 0.3], [12.0, -0.3], [14.5, 0.2], [17.0, 0.0]]}
    - {profile: smoothed_steps, transition: 0.6, levels: [[1.0, -0.4], [3.5, 0.2], [6.0, -0.3], [8.5, 0.3], [11.0, -0.2], [13.5, 0.4], [16.0, 0.0]]}
    - {profile: smoothed_steps, transition: 0.6, levels: [[0.8, 0.6], [2.8, 0.0], [4.8, -0.5], [7.3, 0.1], [9.8, -0.3], [12.3, 0.3], [14.8, -0.2], [17.3, 0.1]]}
