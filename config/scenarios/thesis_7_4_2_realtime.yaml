# Thesis 7.4.2 in real time: the same arm, noise, payload and reference as
# thesis_7_4_2.yaml, but the sim steps on a 100 Hz wall-clock timer (puma_sim
# mode realtime) and each command acts one sample after the state it answers
# (command_delay 1, as on a real robot); the controller then predicts that
# state (loop_mode realtime, delay_compensation auto = predict).  The
# controller is the default (nothing per arm: the probed start-up and derived
# safe law; the identifier with scaling auto), not thesis_7_4_2's hand-tuned
# puma3 start-up PD: behind the delay that PD had to be lowered by hand, and
# still tracked 1.36x the lockstep run against 1.08x for the default (in
# process, seeds 1-20; docs/method.md section 8).  The identifier resets its
# covariance every 200 updates instead of the thesis's 35: behind the delay
# each reset let the measurement noise move the model (docs/method.md
# section 8, "Resetting less often").  Not deterministic: timing varies.
name: thesis_7_4_2_realtime
description: thesis 7.4.2 with the sim in real time at 100 Hz (one-sample command delay)
duration: 20.0
seed: 1
sim:
  mode: realtime
  command_delay: 1
  initial_position: [0.0, 0.0, 0.0]
  velocity_noise_variance: 0.01
  payload_mass: 2.3
  payload_pickup_time: 3.0
identifier:
  preset: thesis_proposed
  overrides: {network: single_layer, estimator: srls, vff_gamma_min: 0.95, vff_signal: averaged,
              scaling: auto, reset_period: 200}
  y_des: reference
controller:
  preset: default        # nothing per arm (the probed start-up, derived safe law and dither)
reference:
  name: sum_of_sines
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.45, 0.40, 0.0], [0.08, 1.2, 0.5]]}  # peak 1.73 rad/s
    - {profile: sum_of_sines, onset: 1.0, components: [[0.50, 0.35, 0.3], [0.12, 1.0, 1.0]]}  # peak 1.85 rad/s
    - {profile: sum_of_sines, onset: 1.0, components: [[0.30, 0.60, 0.0], [0.08, 1.5, 2.0]]}  # peak 1.88 rad/s
