# Emergency stop while lowering the rated load at rated speed, with an ideal (rigid, instantaneous) brake:
# the upper bound of the stop's rope force. From 30 m the hoist lowers at 90 m/min (synchronous speed
# -157.08 rad/s: the motors regenerate); at t = 8 s the motors are de-energised (power off: a stop of
# category 0, IEC 60204-1, immediate removal of power) and the rigid holding brakes engage at the same
# instant, so the drums stop within two time steps and the ropes' and girder's springs alone stop the
# load. A real brake slips at its torque capacity and engages after a delay:
# sts_emergency_stop_finite_brake.yaml. metrics.json, load_case: peak rope force factor, stopping time
# and distance (the load's and the drums').
schema_version: 1
name: sts_emergency_stop
description: "Emergency stop while lowering the rated load at 90 m/min (power off, rigid brakes at 8 s)"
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
  motor_hoist_right:
    speed: [[0.0, 0.0], [2.0, -157.08]]
    power: [[0.0, 1], [8.0, 0]]
    brake: [[0.0, 0], [8.0, 1]]
load_case: {kind: estop, event_time: 8.0}
video: {enabled: false, camera: spreader}
