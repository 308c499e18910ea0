# Rope length against residual sway: the trolley move of scripts/trolley_travel.yaml (0.5 s ramps,
# 0.47 m, stopped at 3.5 s, braked at 4 s) with the spreader hung at 8 heights, so the hanging rope
# runs from about 0.6 m to 2 m (the trolley's drums are at 2.5 m). The sway the move leaves behind
# after 4 s depends on how the sway period (1.6 s .. 2.8 s) fits the move's accelerate and brake
# phases, 3 s apart: it nearly cancels where the period divides 3 s, and peaks at 1.5 periods.
#   quaycrane sweep scripts/sweeps/rope_length.yaml             (about 60 s on 2 cores)
# (Once input shapers exist, the same sweep of a shaper's design frequency error is the classic
# sensitivity curve.)
sweep_version: 1
name: rope_length
description: "Residual sway after a trolley move against the hanging rope length (spreader height)"
base: ../trolley_travel.yaml
set: {duration: 8.0}
grid:
  initial.spreader_height: [0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8]   # m; rope length ~ 2.5 m - height - sheaves
residual_sway_after: 4.0      # s: the trolley is stopped (3.5 s) and braked (4 s)
figures: [residual_sway_y, residual_sway_x, peak_sway_y, trolley_travel]
