# One reference for any arm: sums of sines about the initial position whose
# amplitudes are fractions of each joint's half range (relative_to: joint_limits);
# the three entries are cycled over the arm's joints.  On the PUMAs' nominal
# +-pi limits: amplitudes up to 0.25 rad, peak speeds 0.8 rad/s; UR5 (+-2 pi):
# twice that.
name: ref_relative_sines
description: sums of sines relative to the joint limits (any arm)
duration: 20.0
reference:
  name: relative_sines
  relative_to: joint_limits
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.06, 0.40, 0.0], [0.015, 1.2, 0.5]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.06, 0.35, 0.3], [0.02, 1.0, 1.0]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.04, 0.60, 0.0], [0.0125, 1.5, 2.0]]}
