# The tiny BMLiCap model on configs/train/dataset.yaml (2 cores, CPU):
# `bmlicap train --config configs/train/tiny.yaml --data data/train_tiny --out out/train_tiny`,
# after `bmlicap pretrain` with `--set encoder=...` (docs/training.md); the whole benchmark with
# its held-out scores is `scripts/bench-training.sh OUT`.
model: tiny
window: 16
stride: 4
points: 256
sampling: random
centering: points
epochs: 10
batch: 8
lr: 5.0e-4
schedule: cosine
warmup_steps: 50
