# A camera fixed on the ceiling looking down at the robot (book 9.10, Fig. 9.30, Example 9.7): the
# image of the robot's point Q is (9.135a) x_im = lambda R(phi_0) (x_Q - c_w) + c_im with
# Table 13.5's lambda = 1 and phi_0 = -pi/2, and the heading phi is read in the image (9.137b).
# 100 frames per second; the book gives no image noise (none here).  The camera stands in the
# world: the mount of the scenario's sensor entry is not used.
type: ceiling_camera
description: ceiling camera reading the robot's image position and heading (9.135a, 9.137)
rate_hz: 100
scale: 1.0
phi0_deg: -90.0
center_world: [0.0, 0.0]
center_image: [0.0, 0.0]
half_size: 20.0
