# The overlapped move cycle of move_cycle_overlap_time_optimal.yaml (the traverse from 2.0 s during the lift,
# the lowering from 6.0 s before the trolley arrives; the traverse time-optimal under the changing rope)
# tracked by the constrained MPC on both axes (controller type mpc, 100 Hz, OSQP): the hoist's QP on its
# double integrator (lift speed 0.06 m/s, 0.2 m/s^2, the hoist's range, the drives' lift force) solved first,
# its predicted heights giving the trolley's QP the sway frequency at each of its 40 steps (0.2 s, 8 s
# horizon), the trolley within 0.15 m/s, 0.3 m/s^2, the drive's force (the MJCF's torque limit), 40 mm of
# sway during the move, 1 mm at the horizon's end, and the rail. docs/guides/mpc-and-rl.md.
schema_version: 1
name: move_cycle_overlap_mpc
description: "The overlapped move cycle tracked by the constrained MPC on the trolley and the hoist"
model: ../mjcf/scaled_prototype/scene.xml
duration: 17.0            # s
timestep: 2.0e-5          # s: as the other move cycles
record_rate: 1000         # Hz
payload: {mass: 0.765}    # kg
initial: {spreader_height: 1.0}
moves:
  - {name: lift, axis: hoist, to: 1.3, speed: 0.06, accel: 0.2, start: 0.5}
  - {name: traverse, axis: trolley, to: 0.6, speed: 0.15, accel: 0.3, start: 2.0, profile: time_optimal, residual_sway: 0.0005, max_sway: 0.034}
  - {name: lower, axis: hoist, to: 1.0, speed: 0.06, accel: 0.2, start: 6.0}
metrics: {sway_tolerance: 0.005, residual_window: 5.0}
controller:
  type: mpc
  rate: 100               # Hz
  horizon: 8.0            # s
  constraints: {speed: 0.15, accel: 0.3, sway: 0.04, arrival_sway: 0.001, rail: true, force: true,
                hoist_speed: 0.06, hoist_accel: 0.2, hoist_range: true, hoist_force: true}   # m/s, m/s^2, m, m, N
  weights: {position: 0.005, speed: 0.05, sway: 0.005, accel: 0.3,
            hoist_position: 0.005, hoist_speed: 0.05, hoist_accel: 0.2}   # Bryson: m, m/s, m, m/s^2
  params: {step: 0.2, axes: [trolley, hoist]}   # s: the prediction step (40 steps)
parameters:
  sensors.record: 1       # record the MJCF's sensors (spreader accelerometer and position) as channels
  sensors.seed: 1         # seed of their Gaussian noise (the MJCF's noise attribute)
