# Regression scenario: 2 short sequences, one subject walking, a few occluders.
# Used by tests and CI: `bmlicap generate --config configs/regression/tiny_walk.yaml --out DIR`.
dataset:
  seed: 1234
  sequences: 2
  frames: 8
  slices: 16

sensor:
  model: os1-64
  columns: 512
  noise:
    enabled: true

scene:
  clutter:
    count: 6
    max_radius_m: 20
  subject:
    actions: [walk]
    path: straight
    min_distance_m: 5
    max_distance_m: 10
    motion_fps: 60
