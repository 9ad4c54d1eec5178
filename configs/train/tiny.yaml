# The tiny BMLiCap model on configs/train/dataset.yaml (2 cores, CPU): pre-train the encoder, then
# train the rest with that encoder fixed (its features computed once per window, so 36 epochs cost
# less than 10 end-to-end ones did). Every frame is seen from the same side (canonical_azimuth),
# and L_FK is the distance, weighted above L_theta and L_M, so that a stride the points leave
# ambiguous is predicted as its likelier pose rather than the mean of both; inference averages the
# windows, four frames apart, that hold each frame (docs/training.md):
# `bmlicap pretrain --config configs/train/tiny.yaml --data data/train_tiny --out out/encoder`
# `bmlicap train --config configs/train/tiny.yaml --data data/train_tiny --out out/train_tiny --set encoder=out/encoder/encoder.pt`
# (`--set freeze_encoder=false` trains the encoder too, with or without one). The whole benchmark
# with its held-out scores is `scripts/bench-training.sh OUT`.
model: tiny
window: 16
stride: 4
infer_stride: 4
infer_blend: mean
points: 256
sampling: random
centering: points
canonical_azimuth: true
freeze_encoder: true
epochs: 36
batch: 8
lr: 5.0e-4
schedule: cosine
warmup_steps: 50
fk_loss: euclidean
w_fk: 4.0
w_theta: 0.5
w_motion: 0.1
pretrain_epochs: 12
