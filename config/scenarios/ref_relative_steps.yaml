# One reference for any arm: offsets are fractions of each joint's
# half range (relative_to: joint_limits), the three entries cycled over the joints;
# on the PUMAs' nominal +-pi limits the offsets are up to 0.25 rad.
name: ref_relative_steps
description: smoothed steps relative to the joint limits (any arm)
duration: 20.0
reference:
  name: relative_steps
  relative_to: joint_limits
  joints:
    - {profile: "smoothed_steps", transition: 0.75, levels: [[0.5, 0.06], [3.0, -0.02], [5.5, 0.05], [8.0, -0.03], [10.5, 0.04], [13.0, -0.04], [15.5, 0.03], [18.0, 0.0]]}
    - {profile: "smoothed_steps", transition: 0.6, levels: [[1.0, -0.05], [3.5, 0.02], [6.0, -0.03], [8.5, 0.03], [11.0, -0.02], [13.5, 0.04], [16.0, 0.0]]}
    - {profile: "smoothed_steps", transition: 0.6, levels: [[0.8, 0.06], [2.8, 0.0], [4.8, -0.05], [7.3, 0.01], [9.8, -0.03], [12.3, 0.03], [14.8, -0.02], [17.3, 0.01]]}
