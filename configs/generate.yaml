# The realistic default dataset: OS1-128 x 1024 at 10 Hz, one subject at 3-30 m,
# 20 random occluders (some physics-driven), four pedestrians walking past,
# rolling shutter with 64 slices and the full noise model. `bmlicap generate --config configs/generate.yaml --out data/train`
dataset:
  seed: 20261212
  sequences: 200
  frames: 64
  slices: 64

sensor:
  model: os1-128
  columns: 1024
  rate_hz: 10

scene:
  clutter:
    count: 20
  pedestrians:
    count: 4
    min_radius_m: 3
    max_radius_m: 25
  subject:
    body: open
    motion: procedural
    path: random_walk
    min_distance_m: 3
    max_distance_m: 30
