# Pioneer 3-DX sonar layout (book L488: 16 sonars, front and rear): positions (m) and headings from
# ARIA's p3dx.p SonarUnit table, 0.21 m above the floor.  The front (0-7) and rear (8-15) arrays
# fire one transducer each per 40 ms slot (25 Hz), so transducers i and i+8 fire together.
type: sonar_array
description: Pioneer 3-DX 16-sonar layout, Polaroid-type transducers, 25 slots/s
rate_hz: 25
frequency_hz: 49400
transducer_radius_m: 0.0192
min_range_m: 0.12
max_range_m: 5.0
sampling: cone
ray_spacing_deg: 0.5
coarse_spacing_deg: 2.0
detection_range_m: 10.0
max_bounces: 2
assumed_temperature_K: 293.15
sigma_fraction: 0.01
noise:
  - {type: quantization, resolution: 0.001}
transducers:
  - {xyz: [0.069, 0.136, 0.21], yaw_deg: 90}
  - {xyz: [0.114, 0.119, 0.21], yaw_deg: 50}
  - {xyz: [0.148, 0.078, 0.21], yaw_deg: 30}
  - {xyz: [0.166, 0.027, 0.21], yaw_deg: 10}
  - {xyz: [0.166, -0.027, 0.21], yaw_deg: -10}
  - {xyz: [0.148, -0.078, 0.21], yaw_deg: -30}
  - {xyz: [0.114, -0.119, 0.21], yaw_deg: -50}
  - {xyz: [0.069, -0.136, 0.21], yaw_deg: -90}
  - {xyz: [-0.157, -0.136, 0.21], yaw_deg: -90}
  - {xyz: [-0.203, -0.119, 0.21], yaw_deg: -130}
  - {xyz: [-0.237, -0.078, 0.21], yaw_deg: -150}
  - {xyz: [-0.255, -0.027, 0.21], yaw_deg: -170}
  - {xyz: [-0.255, 0.027, 0.21], yaw_deg: 170}
  - {xyz: [-0.237, 0.078, 0.21], yaw_deg: 150}
  - {xyz: [-0.203, 0.119, 0.21], yaw_deg: 130}
  - {xyz: [-0.157, 0.136, 0.21], yaw_deg: 90}
groups: [[0, 8], [1, 9], [2, 10], [3, 11], [4, 12], [5, 13], [6, 14], [7, 15]]
crosstalk: true
