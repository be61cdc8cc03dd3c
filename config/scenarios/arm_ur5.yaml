# Arm scenario for sernn-experiment sweep --conditions arm_ur5: the arm, its noise and
# payload, and its hand-tuned PD; the reference is replaced by the sweep's.
name: arm_ur5
description: Universal Robots UR5 (example-robot-data URDF); payload 20 % of its rated 5 kg, picked
  up at 3 s; velocity noise 0.01
duration: 20.0
seed: 1
sim:
  arm_model: ur5
  initial_position: [0.0, -1.0, 1.0, 0.0, 0.0, 0.0]
  velocity_noise_variance: 0.01
  payload_mass: 1.0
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
  pd_kp: [2260.0, 3000.0, 753.0, 217.0, 228.0, 15.4]
  pd_kd: [75.3, 99.9, 25.1, 7.23, 7.6, 0.514]
  dither_amplitude: [1.51, 2.0, 0.502, 0.145, 0.152, 0.0103]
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
