# Arm scenario for sernn-experiment sweep --conditions arm_kinova: the Kinova JACO2
# (example-robot-data's j2s6s200: joints 1, 4 and 6 continuous, no URDF friction), its
# noise and payload, and its PD tuned by rule; a held-out arm of the eleventh session
# (docs/results/arms.md). Its velocity limits (0.63 / 0.84 rad/s) need the gentle sines.
name: arm_kinova
description: Kinova JACO2 6-dof (example-robot-data URDF); payload 20 % of its rated 2.6 kg, picked up at 3 s; velocity noise 0.01
duration: 20.0
seed: 1
# joint 2 at 2.6 rad (its range is 0.82-5.46, pi is upright): beyond ginv's |q| < 3 only
# for joint 4; the default observes positions linearised, so any angle is allowed
sim:
  arm_model: kinova
  initial_position: [0.0, 2.6, 1.0, 4.2, 1.45, 1.3]
  velocity_noise_variance: 0.01
  payload_mass: 0.52
  payload_pickup_time: 3.0
identifier:
  preset: thesis_proposed
  y_des: reference
controller:
  preset: default
# tuned_pd by the arm scenarios' rule, kd_j = 0.3 D_jj(q0) / Ts, kp_j = 30/s kd_j, dither
# 0.02 kd_j, without a per-arm pick
tuned_pd:
  pd_kp: [54.3, 300, 159, 27.5, 27.9, 0.7]
  pd_kd: [1.81, 9.99, 5.29, 0.916, 0.931, 0.0233]
  dither_amplitude: [0.0362, 0.2, 0.106, 0.0183, 0.0186, 0.000466]
reference:
  name: relative_gentle_sines
  relative_to: joint_limits
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.039, 0.40, 0.0], [0.00975, 1.2, 0.5]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.039, 0.35, 0.3], [0.013, 1.0, 1.0]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.026, 0.60, 0.0], [0.008125, 1.5, 2.0]]}
