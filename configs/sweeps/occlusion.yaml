# The occlusion x frame-drop robustness sweep at training scale:
# `bmlicap sweep --config configs/sweeps/occlusion.yaml` (generate, pre-train, train BMLiCap tiny,
# the two baselines and the five ablations, then the sweep and the report; several hours on 2 cores).
# `bmlicap sweep --config configs/sweeps/occlusion.yaml --model mine=ckpt.pt --train-data DIR`
# sweeps a checkpoint of your own on the same scenarios.
run:
  name: occlusion-sweep
  seed: 7001
  out: out/occlusion_sweep
  stages: [generate, pretrain, train, sweep, report]

# The training set of configs/train/dataset.yaml: 64 x 64 frames, OS1-64 x 1024.
generate:
  dataset:
    seed: 7001
    sequences: 64
    frames: 64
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

# The tiny model trained end to end for 10 epochs from the pre-trained encoder of the pretrain stage
# (configs/train/tiny.yaml instead keeps that encoder fixed for 36 epochs, every frame turned to one
# azimuth and L_FK the distance).
train:
  model: tiny
  window: 16
  stride: 4
  points: 256
  epochs: 10
  batch: 8
  lr: 5.0e-4
  warmup_steps: 50
  pretrain_epochs: 5

baselines: [lidarcap, livehps]
ablations: [linear, no_tad, single_level, no_block_mask, no_mma]

# Test scenarios never seen in training: 4 sequences of 64 frames per cell.
sweep:
  occlusion_levels: [0.0, 0.2, 0.4, 0.6, 0.8]
  drop_rates: [0.0, 0.25, 0.5]
  sequences: 4
  frames: 64
  viewer: ["0.0/0", "0.4/0.25", "0.8/0.5"]

evaluate:
  metrics:
    bootstrap_samples: 200
