# Two LiDAR posts around a capture area: the primary OS1-128 and a second OS1-64 on the far side
# of the subject's start, both aimed at it, with pedestrians walking past.
# `bmlicap generate --config configs/two_posts.yaml --out data/two_posts`
dataset:
  seed: 20261214
  sequences: 100
  frames: 64
  slices: 64

sensor:
  model: os1-128
  columns: 1024
  rate_hz: 10

rig:
  - name: far_post
    mount: world
    aim: true
    sensor:
      model: os1-64
      columns: 1024
      rate_hz: 10
      position_m: [16, 0, 2.2]
      rpy_deg: [0, 0, 0]

scene:
  clutter:
    count: 12
  pedestrians:
    count: 3
    min_radius_m: 4
    max_radius_m: 20
  subject:
    body: open
    motion: procedural
    path: random_walk
    min_distance_m: 6
    max_distance_m: 10
