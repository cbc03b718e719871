# 16x12 closed loop on the procedural room, with every sequence feature small
array: {width: 16, height: 12}
pixel: {v_mid: 1.0}
scene: {file: "builtin:room", units: relative, mean_photocurrent: 5.5e-13}
sequencer: {t_adj: 0.0, t_max: 0.1, frame_period: 0.11}
tuner: {policy: paper, delta_t_adj: 800e-6, k1: 1.2, k2: 0.8, criterion: corr}
scenario: {dim_frame: 2, dim_factor: 0.1, window_light: true}
run: {frames: 3}
output: {vcd: sehdr.vcd, plots: false, probes: [{name: a, x: 1, y: 2}]}
#set pixel.v_mid=0.9
#set sequencer.t_adj=1e-3
