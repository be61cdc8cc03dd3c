# Arm scenario for sernn-experiment sweep --conditions arm_puma3: the 3-joint arm of
# Appendix A with velocity noise 0.01 and a payload of 20 % of the thesis's 2.3 kg
# picked up at 3 s; the controller's puma3 preset is its hand tuning (the PD
# 3000/6000/300, 100/200/3 and the dither 2/4/0.2 were tuned for this arm), so it has no
# tuned_pd section.  The reference is replaced by the sweep's.
name: arm_puma3
description: 3-joint PUMA of Appendix A, payload 0.46 kg (20 % of 2.3 kg) at 3 s; noise 0.01
duration: 20.0
seed: 1
sim:
  arm_model: puma3
  initial_position: [0.0]
  velocity_noise_variance: 0.01
  payload_mass: 0.46
  payload_pickup_time: 3.0
# identifier and controller: the nodes' defaults (nothing per arm: the identifier scales its
# signals, scaling auto; the controller's start-up, safe law and dither come from its own
# measurements; docs/results/arms.md)
identifier:
  preset: thesis_proposed
  y_des: reference
controller:
  preset: default
reference:
  name: relative_sines
  relative_to: joint_limits
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.06, 0.40, 0.0], [0.015, 1.2, 0.5]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.06, 0.35, 0.3], [0.02, 1.0, 1.0]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.04, 0.60, 0.0], [0.0125, 1.5, 2.0]]}
