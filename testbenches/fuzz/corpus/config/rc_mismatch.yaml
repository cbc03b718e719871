# finite-RC switches with mismatch, noise and charge injection
array: {width: 6, height: 4}
switches: {model: rc, r_on: 1e4, pulse_width: 1e-6, charge_injection: {enabled: true}}
mismatch: {enabled: true, c_a_sigma_rel: 0.01, r_on_sigma_rel: 0.05}
noise: {enabled: true}
sequencer: {t_adj: 1e-3, t_max: 0.01, frame_period: 0.02}
tuner: {policy: fixed}
#set switches.r_on=2e4
#set output.vcd_samples_per_frame=10
