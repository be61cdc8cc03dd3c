# ref_relative_sines at 0.65 of the amplitudes, for arms whose velocity limits the full
# one passes (the Kinova JACO2's 0.63 rad/s: there the full one asks 0.82 rad/s of its
# continuous joint 1, counted +-pi; this one 0.54). On +-pi limits: peak speeds 0.52 rad/s.
name: ref_relative_gentle_sines
description: sums of sines relative to the joint limits, 0.65 of the amplitudes of ref_relative_sines
duration: 20.0
reference:
  name: relative_gentle_sines
  relative_to: joint_limits
  joints:
    - {profile: sum_of_sines, onset: 1.0, components: [[0.039, 0.40, 0.0], [0.00975, 1.2, 0.5]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.039, 0.35, 0.3], [0.013, 1.0, 1.0]]}
    - {profile: sum_of_sines, onset: 1.0, components: [[0.026, 0.60, 0.0], [0.008125, 1.5, 2.0]]}
