# Thesis 7.4.2 with joint encoders (an option beyond the thesis, which measures
# velocity only): the sim also publishes position, with noise variance 1e-8 rad^2
# (std 0.1 mrad, a 16-bit encoder), and the controller uses it as Y(k) instead
# of integrating the noisy velocity (eq. 2.48). Everything else as thesis_7_4_2.
name: thesis_7_4_2_encoders
description: thesis 7.4.2 (noise 0.01, 2.3 kg payload at 3 s) with joint encoders
duration: 20.0
seed: 1
sim:
  initial_position: [0.0, 0.0, 0.0]
  velocity_noise_variance: 0.01
  payload_mass: 2.3
  payload_pickup_time: 3.0
  publish_position: true
  position_noise_variance: 1.0e-8
identifier:
  preset: thesis_proposed
  overrides: {network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged}
  y_des: reference
controller:
  preset: puma3          # the start-up PD tuned by hand for this arm (the default: none)
  position_source: measured
reference:
  name: sum_of_sines
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.45, 0.40, 0.0], [0.08, 1.2, 0.5]]}  # peak 1.73 rad/s
    - {profile: sum_of_sines, onset: 1.0, components: [[0.50, 0.35, 0.3], [0.12, 1.0, 1.0]]}  # peak 1.85 rad/s
    - {profile: sum_of_sines, onset: 1.0, components: [[0.30, 0.60, 0.0], [0.08, 1.5, 2.0]]}  # peak 1.88 rad/s
