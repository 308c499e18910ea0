# One trolley move at a fixed hoist height, planned in the load's units: 0.6 m along the rail at up to
# 0.15 m/s and 0.3 m/s^2 (assumed, as in move_cycle.yaml: a brisk scaled operator), from 0.5 s, with
# the spreader at 1.0 m (sway mode 0.419 Hz, quaycrane_mj.control.sway_frequency). The trolley rests
# 4.5 s later (unshaped); metrics.json gives the sway it leaves over the 5 s after that
# (phases.traverse: residual_sway_y). With a shaper on motor_trolley (--set
# motors.motor_trolley.shaper.type=zv) the move ends up to one design period later; 14 s covers a ZVD
# shaper designed at 0.3 Hz and its 5 s window. scripts/sweeps/shaper_frequency.yaml sweeps the
# shaper's design frequency on this move.
schema_version: 1
name: trolley_move
description: "One 0.6 m trolley move at a fixed height (1.0 m), and the sway it leaves behind"
model: ../mjcf/scaled_prototype/scene.xml
duration: 14.0            # s
timestep: 1.0e-4          # s: exact drive chains (docs/performance.md)
record_rate: 1000         # Hz
payload: {mass: 0.765}    # kg (Table 1)
initial: {spreader_height: 1.0}
moves:
  - {name: traverse, axis: trolley, to: 0.6, speed: 0.15, accel: 0.3, start: 0.5}
metrics: {sway_tolerance: 0.005, residual_window: 5.0}
video: {enabled: false, camera: spreader}
