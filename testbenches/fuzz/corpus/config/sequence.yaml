# sequences: lights, spots, flicker, illumination keys, pan
array: {width: 8, height: 8}
scene: {file: "builtin:room"}
sequence:
  illumination: {interpolation: linear, keys: [[0, 1.0], [4, 0.5]]}
  lights: [{rect: {x: 1, y: 1, w: 2, h: 2}, gain: 3, on: 1, off: 3}]
  spots: [{x0: 1, y0: 1, vx: 0.5, vy: 0.2, sigma: 1.5, peak: 1e-9}]
  flicker: {frequency: 100, depth: 0.5, segments: 8}
  pan: {vx: 1, vy: 0}
#set sequence.flicker.frequency=120
