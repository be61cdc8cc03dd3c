# Arm scenario for sernn-experiment sweep --conditions arm_z1: the arm, its noise and
# payload, and its PD tuned by rule; the reference is replaced by the sweep's. A held-out
# arm of the eleventh session (docs/results/arms.md): none of the defaults was chosen on it.
name: arm_z1
description: Unitree Z1 (example-robot-data URDF, gripper locked; damping and Coulomb friction 1-2 on every joint); payload 20 % of its rated 2 kg, picked up at 3 s; velocity noise 0.01
duration: 20.0
seed: 1
sim:
  arm_model: z1
  initial_position: [0.0, 1.0, -1.0, 0.0, 0.5, 0.0]
  velocity_noise_variance: 0.01
  payload_mass: 0.4
  payload_pickup_time: 3.0
# identifier and controller: the nodes' defaults (nothing per arm)
identifier:
  preset: thesis_proposed
  y_des: reference
controller:
  preset: default
# tuned_pd: the PD baseline (and the start-up / safe law of the puma3 and thesis entries) by
# the arm scenarios' rule, kd_j = 0.3 D_jj(q0) / Ts, kp_j = 30/s kd_j, dither 0.02 kd_j,
# without the per-arm pick of kappa and omega the other arm scenarios had
tuned_pd:
  pd_kp: [85.8, 415, 256, 41.1, 20.2, 0.685]
  pd_kd: [2.86, 13.8, 8.55, 1.37, 0.673, 0.0228]
  dither_amplitude: [0.0572, 0.277, 0.171, 0.0274, 0.0135, 0.000456]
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
