# vision_pan -- the target of book Example 9.1 / Sec 9.5.1 (Fig. 9.4): three point features D, E,
# F on a target frame S that stands d = 2.95 m along the world x axis (N9), on an open floor.
#
# Frame: x east, y north, z up; the floor top is z = 0.  S is at (2.95, 0) with the world's axes.
# The features are short posts (cylinders of radius 0.03 m, 0.1 m tall, centred 0.4 m up, at the
# height of the pan camera): a camera sees each at the bearing of its axis (f = l_f y / x, 9.17):
# - D (red)   at S + (0, -0.5):  (2.95, -0.5)
# - E (green) at S + (-0.5, 0): (2.45, 0), nearer the goal than D and F
# - F (blue)  at S + (0, 0.5):   (2.95, 0.5)
name: vision_pan
description: three coloured posts D, E, F on a target 2.95 m along x (book Example 9.1, N9)
indoor: true
start_pose: [0.0, 0.0, 0.0]
materials:
  floor:
    color: [0.55, 0.55, 0.52]
meshes:
- name: floor
  file: ../open_plane/floor.ply
  pose:
    xyz: [0.0, 0.0, -0.05]
  material: floor
  obstacle: false
landmarks:
- {name: D, position: [2.95, -0.5, 0.4], radius_m: 0.03, shape: cylinder, height_m: 0.1, color: [0.9, 0.1, 0.1]}
- {name: E, position: [2.45, 0.0, 0.4], radius_m: 0.03, shape: cylinder, height_m: 0.1, color: [0.1, 0.8, 0.1]}
- {name: F, position: [2.95, 0.5, 0.4], radius_m: 0.03, shape: cylinder, height_m: 0.1, color: [0.1, 0.2, 0.9]}
