# Emergency stop while lowering the rated load at rated speed, with the holding brakes a real crane has:
# a Coulomb torque capacity and an engagement delay. From 30 m the hoist lowers at 90 m/min (synchronous
# speed -157.08 rad/s); at t = 8 s the motors are de-energised (power off, stop category 0 of IEC
# 60204-1: no drive torque from then on) and the brakes are commanded; they bite brake_delay = 0.2 s
# later. In between the load, the drums and the motors' rotors fall freely (about 1.2 m/s^2 at the load);
# then each brake slips at its capacity until the drums stop (about 1.6 m/s^2 of deceleration).
#   brake_torque = 8972 N m at the motor shaft: 2.0 x the rated motor torque tau_n = 4486 N m
#     (mjcf/sts_65t/README.md), the top of the issue's 1.6-2x; 2.35 x the rated load's 3821 N m per motor.
#   brake_delay = 0.2 s: assumed, the closing time of an electro-hydraulic thruster or spring-applied disc
#     brake (makers list about 0.1-0.4 s; not checked against one datasheet).
# The rated-load stop with the ideal brake is sts_emergency_stop.yaml (the upper bound of the rope force).
# metrics.json, load_case: peak rope force factor, stopping time and distance (the load's and the drums'),
# the peak speed gained in the delay, the braking deceleration.
schema_version: 1
name: sts_emergency_stop_finite_brake
description: "Emergency stop while lowering the rated load at 90 m/min (power off at 8 s, 2x rated-torque brakes after 0.2 s)"
model: ../mjcf/sts_65t/scene.xml
duration: 12.0
timestep: 1.0e-3
record_rate: 200
initial: {spreader_height: 30.0}
motors:
  motor_hoist_left:
    speed: [[0.0, 0.0], [2.0, -157.08]]
    power: [[0.0, 1], [8.0, 0]]
    brake: [[0.0, 0], [8.0, 1]]
    brake_torque: 8972.0
    brake_delay: 0.2
  motor_hoist_right:
    speed: [[0.0, 0.0], [2.0, -157.08]]
    power: [[0.0, 1], [8.0, 0]]
    brake: [[0.0, 0], [8.0, 1]]
    brake_torque: 8972.0
    brake_delay: 0.2
load_case: {kind: estop, event_time: 8.0}
video: {enabled: false, camera: spreader}
