# Thesis 7.4.1: no measurement noise, no payload, fast references (peak joint
# speed about 2 rad/s).  The sinusoids rise through a 1.0 s onset envelope
# from rest at q0; the peak torque they need is within 0.65 of the limits.
name: thesis_7_4_1
description: LOQ tracking, no noise, no payload, fast sinusoids (thesis 7.4.1)
duration: 20.0
seed: 1
sim:
  initial_position: [0.0, 0.0, 0.0]
  velocity_noise_variance: 0.0
  payload_mass: 0.0
identifier:
  preset: thesis_proposed
  overrides: {network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged}
  y_des: reference
controller:
  preset: puma3          # the start-up PD tuned by hand for this arm (the default: none)
reference:
  name: sines_fast
  joints:
    - {profile: sinusoid, amplitude: 0.50, frequency: 0.50, phase: 0.0, onset: 1.0}   # peak 1.57 rad/s
    - {profile: sinusoid, amplitude: 0.60, frequency: 0.53, phase: 0.0, onset: 1.0}   # peak 2.00 rad/s
    - {profile: sinusoid, amplitude: 0.40, frequency: 0.75, phase: 0.0, onset: 1.0}   # peak 1.88 rad/s
