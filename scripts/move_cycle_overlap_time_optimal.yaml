# The move cycle with the motions overlapped (open loop): the traverse starts while the container is still
# rising and the lowering starts before the trolley arrives, the way a crane driver runs a cycle. The
# traverse is time-optimal for the rope length the hoist's plan gives at each instant (moves[].profile:
# time_optimal with the hoist moving: each of its 80 steps takes the sway frequency at the planned height,
# quaycrane_mj.control.time_optimal; docs/guides/mpc-and-rl.md), at most 0.5 mm of residual sway on that
# model. The lowering is listed after the traverse and overlaps it: the planner plans the moves again with
# the whole hoist plan (quaycrane_mj.control.moves.plan). Limits as in move_cycle.yaml (hoist 0.06 m/s,
# 0.2 m/s^2; trolley 0.15 m/s, 0.3 m/s^2: assumed, a brisk scaled operator). The starts (2.0 s: the
# container 0.09 m up; 6.0 s: 0.8 s before the trolley's arrival) are assumed clearances. The same cycle
# tracked by the MPC on both axes: move_cycle_overlap_mpc.yaml.
schema_version: 1
name: move_cycle_overlap_time_optimal
description: "Hoist 0.3 m, traverse 0.6 m from 2.0 s, lower 0.3 m from 6.0 s; the traverse time-optimal under the changing rope"
model: ../mjcf/scaled_prototype/scene.xml
duration: 17.0            # s
timestep: 2.0e-5          # s: as the other move cycles
record_rate: 1000         # Hz
payload: {mass: 0.765}    # kg
initial: {spreader_height: 1.0}
moves:
  - {name: lift, axis: hoist, to: 1.3, speed: 0.06, accel: 0.2, start: 0.5}
  - {name: traverse, axis: trolley, to: 0.6, speed: 0.15, accel: 0.3, start: 2.0, profile: time_optimal, residual_sway: 0.0005}
  - {name: lower, axis: hoist, to: 1.0, speed: 0.06, accel: 0.2, start: 6.0}
metrics: {sway_tolerance: 0.005, residual_window: 5.0}
