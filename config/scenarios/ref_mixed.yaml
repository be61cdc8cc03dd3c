# Different profile per joint: raised cosine, slow sinusoid with onset, and a
# fast sum of sines (7.4.2 conditions).
name: ref_mixed
description: raised cosine / sinusoid / sum of sines, noise 0.01, payload 2.3 kg at 3 s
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
  name: mixed
  joints:
    - {profile: raised_cosine, amplitude: 0.40, frequency: 0.60}                          # peak 1.51
    - {profile: sinusoid, amplitude: 0.45, frequency: 0.35, phase: 0.0, onset: 0.5}     # peak ~1.0
    - {profile: sum_of_sines, onset: 0.4, components: [[0.18, 1.1, 0.0], [0.05, 2.2, 1.0]]}  # <= 1.93
