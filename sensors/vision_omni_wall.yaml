# The hyperbolic omnidirectional camera of book Example 4.1 (4 mm lens, rim at 190 px) reading the
# distance and relative heading of a wall on the robot's right (book 9.5.2): a Sobel gradient of
# the image, the first floor edge along each azimuth from -130 to -50 deg, its depression angle ->
# range (the viewpoint 0.5 m above the floor), a straight line fitted to the edge points.
# Pixel noise: variance 2 px^2 on every edge point (N12).
type: omni_feature_camera
description: omni camera reading a wall's distance from its floor edge
rate_hz: 10
width: 400
height: 400
mirror:
  shape: hyperbolic
  design: {l_f_m: 0.004, r_top_m: 0.030, r_pixel: 190, t_pixel_m: 1.0e-5, p_over_q: 1.2}
features: {kind: floor_edge, floor_depth_m: 0.5, sector_deg: [-130, -50], sector_step_deg: 2.0, edge_threshold: 40}
noise: {variance_px2: 2.0}
