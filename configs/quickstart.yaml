# The main job on the embedded defaults: `scripts/bmlicap run configs/quickstart.yaml`.
# Every key and its meaning: `bmlicap inspect config --schema`.
run:
  name: quickstart
  seed: 20261212
  out: out/quickstart
  stages: [generate, pretrain, train, infer, evaluate, sweep, report, representation_study]

# A small synthetic training set: OS1-64 x 1024, procedural subjects among random
# occluders, rolling shutter and the full noise model.
generate:
  dataset:
    seed: 20261212
    sequences: 8
    frames: 32
    val_fraction: 0.25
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

# The closed loop: PointNet++ pre-trained on the set's human instances, then the tiny BMLiCap
# model and a LiDARCap-like baseline trained for a few epochs, run and scored on the held-out
# sequences beside a mean-pose baseline. A demo of the loop, not of the accuracy:
# configs/train/ and configs/sweeps/occlusion.yaml hold the set and schedule for that.
baselines: [lidarcap]

train:
  model: tiny
  window: 16
  stride: 4
  points: 128
  epochs: 4
  batch: 8
  lr: 1.0e-3
  warmup_steps: 10
  pretrain_epochs: 2

evaluate:
  split: val
  metrics:
    bootstrap_samples: 200

# Every model on fresh test scenarios at 5 occlusion levels x 3 frame-drop rates (2 sequences of
# 32 frames each), then the report (report/index.html).
sweep:
  occlusion_levels: [0.0, 0.2, 0.4, 0.6, 0.8]
  drop_rates: [0.0, 0.25, 0.5]
  sequences: 2
  frames: 32
  viewer: ["0.4/0.25"]

# The representation study on the procedural motion library.
motion:
  source: procedural
  clips: 16
  frames: 320
  fps: 30

representation_study:
  window: 32
  fractions: [0.5, 0.25, 0.125, 0.0625]
