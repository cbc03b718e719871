# Not a sweep spec (hence .yml, which the sweep-spec test skips): read by scripts/off_leakage_study.py.
# Switch off-leakage study (docs/models/switch_off_leakage.md, section 6):
# image error against rho = R_off*C_a/T_adj on builtin and real scenes.
# Run: /usr/bin/python3 scripts/off_leakage_study.py [--out out/off_leakage]
# Scenes under ../shared are skipped, saying so, when absent.
t_adj: [5.6e-3, 12.8e-3]            # s: the paper's two optima
r_off: [3e11, 1e12, 3e12, 1e13, 3e13, 1e14, 3e14, 1e15, 3e15, 1e16]   # Ohm, plus the reference inf
c_a: 20e-15                         # F (pixel.c_a default)
size: [320, 240]                    # the prototype (QVGA)
check_size: [1920, 1080]            # the locality check: same scene at 1080p, T_adj = 5.6 ms
check_r_off: [1e13, 1e14, 1e15]
check_set: {sequencer.t_row: 1e-6, host_link.bandwidth: 1e10}   # 1080p: readout and link within the frame period
scenes:
  - {name: room, set: {}}
  - {name: lognormal, set: {scene.file: "builtin:lognormal"}}
  - {name: memorial, set: {scene.file: "../shared/scenes/hdr/memorial_o876.hdr", scene.units: relative}}
  - {name: bottles, set: {scene.file: "../shared/scenes/hdr/bottles.hdr", scene.units: relative}}
# Every run: one frame at a fixed T_adj, no scenario extras, 16-bit ADC codes so
# that Vpx is read back to 23 uV (errors are then expressed in 8- and 10-bit LSBs).
common:
  tuner.policy: fixed
  scenario.window_light: false
  scenario.dim_frame: 0
  adc.bits: 16
  output.png_every: 1
  output.plots: false
# TMQI of the closed loop (sehdr compare --techniques paper) with leakage.
tmqi_scenes: [room, memorial]
tmqi_r_off: [1e12, 1e13, 1e14, 1e15]
tmqi_loop_frames: 12
