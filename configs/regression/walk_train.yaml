# Regression scenario (docs/regression.md): `bmlicap regress configs/regression/walk_train.yaml`
# runs it and compares with walk_train.golden.json. 4 sequences of 24 frames of a subject walking
# (fixed seed; seq_000000 is the val split), then the tiny BMLiCap model trained by a fixed 5-epoch
# recipe, then inferred and scored on seq_000000. A fingerprint of the loop, not an accuracy benchmark (configs/train/).
# Changing anything here changes the goldens: rerun with --update-golden and commit the diff.
run:
  name: walk_train
  seed: 4245
  out: out/regression/walk_train
  stages: [generate, train, infer, evaluate]

generate:
  dataset:
    seed: 4245
    sequences: 4
    frames: 24
    val_fraction: 0.25
    slices: 16
  sensor:
    model: os1-64
    columns: 512
  scene:
    clutter:
      count: 6
      max_radius_m: 20
    subject:
      actions: [walk]
      path: straight
      min_distance_m: 4
      max_distance_m: 8
      motion_fps: 30
  output:
    frame_pcd: false

train:
  model: tiny
  window: 16
  stride: 4
  points: 128
  epochs: 5
  batch: 8
  lr: 2.0e-3
  warmup_steps: 2
  seed: 4245
  # best.pt by the regressed joints, the output the evaluate bounds below score.
  select_best: joints

evaluate:
  split: val
  metrics:
    bootstrap_samples: 0
    # The joints the tiny model regresses, as when these bounds were set (the default, auto,
    # scores the joints of its poses).
    joints_from: joints
