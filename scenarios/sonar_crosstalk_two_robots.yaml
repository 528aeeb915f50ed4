# Two robots with 24-sonar rings pass each other 2 m apart in the calibration room, each on its own
# straight line at 0.3 m/s.  Each ring fires its groups of four transducers (sensors/sonar_ring24.yaml);
# the first robot's ring at 20 slots/s, the second's at 25, so their pings meet with firing offsets of
# 0, 10, 20, ... ms.  A transducer facing the other robot hears the other ring's pings: directly (a
# reading of half the transducer distance, minus v dt / 2 for a ping fired dt earlier, plus v dt / 2
# for one fired dt later, inside its 29 ms listening window) and scattered by the walls; `echo_kind`
# of those readings is `robot_crosstalk` (docs/sensors.md, "Sonar arrays").  Each ring's readings
# reach the estimator 30 ms after they fire, once the other ring's later pings are known.
# Run: wmr-sense run scenarios/sonar_crosstalk_two_robots.yaml
name: sonar_crosstalk_two_robots
description: two robots with sonar rings passing each other; each ring hears the other's pings
world: calibration
robot: robots/diff_drive.yaml
start_pose: [-4.0, -1.0, 0.0]
duration_s: 20
seed: 1
physics_rate_hz: 100
log_rate_hz: 20
feedback: truth
body_material: wood
sensors:
  ring:
    spec: sensors/sonar_ring24.yaml
    mount: {xyz: [0.0, 0.0, 0.0]}
estimator: {type: truth}
controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
reference: {type: line, start: [-4.0, -1.0], heading_deg: 0.0, speed_m_s: 0.3}
robots:
  oncoming:
    robot: robots/diff_drive.yaml
    start_pose: [4.0, 1.0, 180.0]
    feedback: truth
    body_material: wood
    sensors:
      ring:
        spec: sensors/sonar_ring24.yaml
        mount: {xyz: [0.0, 0.0, 0.0]}
        rate_hz: 25
    estimator: {type: truth}
    controller: {type: lyapunov_tracking, rate_hz: 20, K_x: 1.0, K_phi: 3.0}
    reference: {type: line, start: [4.0, 1.0], heading_deg: 180.0, speed_m_s: 0.3}
