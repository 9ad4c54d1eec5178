# A training set for the tiny model: 192 sequences x 24 frames (4608 frames, 10 Hz) of procedural
# subjects 4-12 m from an OS1-64 x 1024, random occluders kept off the subject's path (so
# occlusion stays low), rolling shutter and the full noise model. Human crops only.
# `bmlicap generate --config configs/train/dataset.yaml --out data/train_tiny --workers 2`
dataset:
  seed: 7001
  sequences: 192
  frames: 24
  slices: 32
  val_fraction: 0.15

sensor:
  model: os1-64
  columns: 1024

scene:
  clutter:
    count: 12
    keep_out_m: 1.5
  subject:
    path: random_walk
    min_distance_m: 4
    max_distance_m: 12
    motion_fps: 30

output:
  frame_pcd: false
