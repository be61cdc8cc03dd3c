# Arm scenario for sernn-experiment sweep --conditions arm_xarm7: the arm, its noise and
# payload, and its PD tuned by rule; the reference is replaced by the sweep's. A held-out
# arm of the eleventh session (docs/results/arms.md): none of the defaults was chosen on it.
name: arm_xarm7
description: UFactory xArm7 (example-robot-data URDF; damping 2-10 N m s/rad and Coulomb friction 1 N m on every joint); payload 20 % of its rated 3.5 kg, picked up at 3 s; velocity noise 0.01
duration: 20.0
seed: 1
# q0 away from the upright home, where joints 1 and 3 (and 5 and 7) share an axis and even a
# decoupled PD runs away in the counter-rotating mode (docs/results/arms.md)
sim:
  arm_model: xarm7
  initial_position: [0.0, -0.8, 0.0, 1.2, 0.0, 1.2, 0.0]
  velocity_noise_variance: 0.01
  payload_mass: 0.7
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
  pd_kp: [150, 971, 533, 407, 3.74, 10.5, 0.126]
  pd_kd: [5, 32.4, 17.8, 13.6, 0.125, 0.349, 0.0042]
  dither_amplitude: [0.1, 0.647, 0.355, 0.272, 0.00249, 0.00698, 8.4e-05]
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
