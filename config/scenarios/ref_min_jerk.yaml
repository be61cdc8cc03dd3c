# Minimum-jerk point-to-point moves with dwells (7.4.2 conditions).
# Peak speed of a segment = 1.875 |dq| / T: <= 1.88 / 1.67 / 1.69 rad/s.
name: ref_min_jerk
description: minimum-jerk point-to-point, noise 0.01, payload 2.3 kg at 3 s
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
  name: min_jerk
  joints:
    - {profile: min_jerk, points: [[0, 0], [0.5, 0], [1.5, 0.8], [2, 0.8], [3, -0.2], [3.5, -0.2], [4.5, 0.5], [5, 0.5], [6, 0], [6.5, 0], [7.5, 0.8], [8, 0.8], [9, -0.2], [9.5, -0.2], [10.5, 0.5], [11, 0.5], [12, 0], [12.5, 0], [13.5, 0.8], [14, 0.8], [15, -0.2], [15.5, -0.2], [16.5, 0.5], [17, 0.5], [18, 0], [18.5, 0], [19.5, 0.8], [20, 0.8]]}
    - {profile: min_jerk, points: [[0, 0], [0.5, 0], [1.4, -0.5], [2, -0.5], [2.9, 0.3], [3.5, 0.3], [4.4, -0.2], [5, -0.2], [5.9, 0.4], [6.5, 0.4], [7.4, -0.5], [8, -0.5], [8.9, 0.3], [9.5, 0.3], [10.4, -0.2], [11, -0.2], [11.9, 0.4], [12.5, 0.4], [13.4, -0.5], [14, -0.5], [14.9, 0.3], [15.5, 0.3], [16.4, -0.2], [17, -0.2], [17.9, 0.4], [18.5, 0.4], [19.4, -0.5], [20, -0.5]]}
    - {profile: min_jerk, points: [[0, 0], [0.7, 0], [1.7, 0.5], [2.1, 0.5], [3.1, -0.3], [3.5, -0.3], [4.5, 0.3], [4.9, 0.3], [5.9, -0.4], [6.3, -0.4], [7.3, 0.5], [7.7, 0.5], [8.7, -0.3], [9.1, -0.3], [10.1, 0.3], [10.5, 0.3], [11.5, -0.4], [11.9, -0.4], [12.9, 0.5], [13.3, 0.5], [14.3, -0.3], [14.7, -0.3], [15.7, 0.3], [16.1, 0.3], [17.1, -0.4], [17.5, -0.4], [18.5, 0.5], [18.9, 0.5]]}
