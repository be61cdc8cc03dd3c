# Arm scenario for sernn-experiment sweep --conditions arm_panda: the arm, its noise and
# payload, and its hand-tuned PD; the reference is replaced by the sweep's.
name: arm_panda
description: Franka Panda (example-robot-data URDF, fingers locked); payload 20 % of its rated 3
  kg, picked up at 3 s; velocity noise 0.01
duration: 20.0
seed: 1
sim:
  arm_model: panda
  initial_position: [0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785]
  velocity_noise_variance: 0.01
  payload_mass: 0.6
  payload_pickup_time: 3.0
# identifier and controller: the nodes' defaults (nothing per arm: the identifier scales its
# signals, scaling auto; the controller's start-up, safe law and dither come from its own
# measurements; docs/results/arms.md)
identifier:
  preset: thesis_proposed
  y_des: reference
controller:
  preset: default
# tuned_pd: the PD (the sweep's PD baseline, and the start-up / safe law of the puma3 and
# thesis entries on this arm) tuned once for this arm, not used by the default controller:
# kd_j = 0.3 D_jj(q0) / Ts, kp_j = 30/s kd_j (D: the arm's inertia matrix at the
# initial position; kappa and omega picked from 0.1/0.3/0.6 x 10/30 on seed 1);
# dither 0.02 kd_j (the PUMA 3 default's ratio on joints 1-2).
tuned_pd:
  pd_kp: [477.0, 1400.0, 886.0, 861.0, 39.0, 48.8, 6.02]
  pd_kd: [15.9, 46.6, 29.5, 28.7, 1.3, 1.63, 0.201]
  dither_amplitude: [0.318, 0.932, 0.591, 0.574, 0.026, 0.0326, 0.00401]
reference:
  name: relative_sines
  relative_to: joint_limits
  joints:
  - profile: sum_of_sines
    onset: 1.0
    components:
    - [0.06, 0.4, 0.0]
    - [0.015, 1.2, 0.5]
  - profile: sum_of_sines
    onset: 1.0
    components:
    - [0.06, 0.35, 0.3]
    - [0.02, 1.0, 1.0]
  - profile: sum_of_sines
    onset: 1.0
    components:
    - [0.04, 0.6, 0.0]
    - [0.0125, 1.5, 2.0]
