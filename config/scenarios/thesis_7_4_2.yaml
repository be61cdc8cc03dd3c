# Thesis 7.4.2 (the main demo job): velocity noise variance 0.01 (rad/s)^2,
# 2.3 kg payload picked up at k = 300 (3 s), different references, same
# design parameters as 7.4.1; the identifier uses the thesis's averaged
# forgetting signal of eq. 7.6 (y_act + y_nn + y_des), y_des = qd_d(k).
name: thesis_7_4_2
description: LOQ tracking with velocity noise 0.01 and a 2.3 kg payload at 3 s (thesis 7.4.2)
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
  name: sum_of_sines
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.45, 0.40, 0.0], [0.08, 1.2, 0.5]]}  # peak 1.73 rad/s
    - {profile: sum_of_sines, onset: 1.0, components: [[0.50, 0.35, 0.3], [0.12, 1.0, 1.0]]}  # peak 1.85 rad/s
    - {profile: sum_of_sines, onset: 1.0, components: [[0.30, 0.60, 0.0], [0.08, 1.5, 2.0]]}  # peak 1.88 rad/s
