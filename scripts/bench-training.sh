#!/usr/bin/env bash
# The [N] training benchmark: generates configs/train/dataset.yaml, trains the tiny BMLiCap
# (configs/train/tiny.yaml) and scores it on the held-out sequences of the set's val split and
# on a second, freshly seeded set that no training step saw. Prints each stage's wall time and
# the scores beside the mean-pose baseline. PRETRAIN=0 skips the encoder's pre-training (and then
# trains the encoder too: tiny.yaml keeps a pre-trained one fixed).
# Usage: scripts/bench-training.sh OUT [train arguments, e.g. --set epochs=10]
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
out="${1:?usage: bench-training.sh OUT [extra train arguments]}"
shift
# scripts/bmlicap (builds first), or the binary named by $BMLICAP with the same thread settings.
bml="${BMLICAP:-$root/scripts/bmlicap}"
export OMP_WAIT_POLICY="${OMP_WAIT_POLICY:-passive}" OPENBLAS_THREAD_TIMEOUT="${OPENBLAS_THREAD_TIMEOUT:-4}"
mkdir -p "$out"
stamp() { date +%s.%N; }
elapsed() { awk -v a="$1" -v b="$2" 'BEGIN { printf "%.1f", b - a }'; }

t0=$(stamp)
"$bml" generate --config "$root/configs/train/dataset.yaml" --out "$out/data" --workers 2 --resume
"$bml" generate --config "$root/configs/train/dataset.yaml" --out "$out/test" --workers 2 --resume \
  --set dataset.seed=9001 --set dataset.sequences=16 --set dataset.frames=64
t1=$(stamp)
# The encoder pre-trained on the set's single frames first, unless PRETRAIN=0.
encoder=(--set freeze_encoder=false)
if [ "${PRETRAIN:-1}" != "0" ]; then
  "$bml" pretrain --config "$root/configs/train/tiny.yaml" --data "$out/data" --out "$out/encoder"
  encoder=(--set "encoder=$out/encoder/encoder.pt")
fi
"$bml" train --config "$root/configs/train/tiny.yaml" --data "$out/data" --out "$out/train" "${encoder[@]}" "$@"
t2=$(stamp)
"$bml" infer --data "$out/data" --checkpoint "$out/train/best.pt" --out "$out/pred_val"
"$bml" infer --data "$out/test" --split all --checkpoint "$out/train/best.pt" --out "$out/pred_test"
"$bml" evaluate --pred "$out/pred_val" --data "$out/data" --split val --json "$out/val.json" | tee "$out/val.txt"
"$bml" evaluate --pred "$out/pred_test" --data "$out/test" --split all --json "$out/test.json" | tee "$out/test.txt"
echo "bench-training: generate $(elapsed "$t0" "$t1") s, pre-train + train $(elapsed "$t1" "$t2") s (budget 1200 s)"
echo "bench-training: val split:   $(grep -E '^MPJPE' "$out/val.txt")"
echo "bench-training: fresh seed:  $(grep -E '^MPJPE' "$out/test.txt")"
grep -h "baseline" "$out/val.txt" "$out/test.txt" | sed 's/^/bench-training: /'
