array: {width: 12, height: 2}
scene: {file: "builtin:wedge"}
adc: {bits: 12}
tuner: {policy: golden, criterion: entropy}
#set scene.builtin.steps=6
