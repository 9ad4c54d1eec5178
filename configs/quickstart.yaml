# The main job on the embedded defaults: `scripts/bmlicap run configs/quickstart.yaml`.
# Every key and its meaning: `bmlicap inspect config --schema`.
run:
  name: quickstart
  seed: 20261212
  out: out/quickstart
  stages: [generate, representation_study]

# A small synthetic training set: OS1-64 x 1024, procedural subjects among random
# occluders, rolling shutter and the full noise model.
generate:
  dataset:
    seed: 20261212
    sequences: 8
    frames: 32
    slices: 32
  sensor:
    model: os1-64
    columns: 1024
  scene:
    clutter:
      count: 20
    subject:
      min_distance_m: 4
      max_distance_m: 15
      motion_fps: 60

# The representation study on the procedural motion library.
motion:
  source: procedural
  clips: 16
  frames: 320
  fps: 30

representation_study:
  window: 32
  fractions: [0.5, 0.25, 0.125, 0.0625]
