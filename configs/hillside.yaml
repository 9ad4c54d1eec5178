# The default dataset on uneven ground: an 8 degree hillside with bumps of up to 0.4 m.
# `bmlicap generate --config configs/hillside.yaml --out data/hillside`
dataset:
  seed: 20261213
  sequences: 200
  frames: 64
  slices: 64

sensor:
  model: os1-128
  columns: 1024
  rate_hz: 10

scene:
  ground:
    kind: heightfield
    slope_deg: 8
    slope_azimuth_deg: 30
    amplitude_m: 0.4
    wavelength_m: 10
    extent_m: 60
    cell_m: 0.5
  clutter:
    count: 20
  subject:
    body: open
    motion: procedural
    path: random_walk
    min_distance_m: 3
    max_distance_m: 30
