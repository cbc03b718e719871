# What an incomplete GL_EN redistribution does to the image.
#
# QVGA, the default room scene (dim interior, bright window), finite switches
# with the default R_on*C_a = 10 kOhm * 20 fF = 200 ps: the slowest mode's
# time constant is 2.08 us and a 1-LSB residual needs a 10.6 us pulse
# (docs/models/switch_network_rc.md, section 7).  This file uses a 1 us
# pulse: every pulse only partly pulls the Va nodes to the global mean, so
# the adaptation stays partly local and pixels of equal photocurrent in the
# window and in the room end at different codes ("the tone curve stops being
# global").  Compare with a sufficient pulse:
#   sehdr run --config stimuli/scenarios/rc_incomplete_redistribution.yaml --out out/rc_1us
#   sehdr run --config stimuli/scenarios/rc_incomplete_redistribution.yaml \
#             --set switches.pulse_width=30e-6 --out out/rc_30us
#   sehdr run --config stimuli/scenarios/rc_incomplete_redistribution.yaml \
#             --set switches.model=ideal --out out/ideal
# The metric is rc::tone_curve_nonglobality (models/rc/tone_curve_metric.hpp);
# testbenches/sc/test_rc_system.cpp measures it on a half-lit test scene.
array: {width: 320, height: 240}
switches:
  model: rc
  r_on: 10.0e3
  pulse_width: 1.0e-6
sequencer: {t_adj: 5.6e-3, t_max: 0.1, frame_period: 0.11}
tuner: {policy: fixed}
scene: {file: "builtin:room"}
output: {dump_analog: true}
run: {frames: 1}
