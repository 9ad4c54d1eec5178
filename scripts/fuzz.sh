#!/usr/bin/env bash
# Builds the libFuzzer targets with clang (ASan + UBSan) in build-fuzz/ and runs
# each on a working copy of its seed corpus (tests/fuzz/corpus/<target>).
#   scripts/fuzz.sh [SECONDS] [TARGET...]     default: 60 s, every target
# Exits non-zero on the first crash, leak or sanitizer report (the reproducer
# is left in build-fuzz/artifacts/).
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
seconds="${1:-60}"
shift || true
targets=("$@")
[ ${#targets[@]} -gt 0 ] || targets=(config npy bvh calibration)
build="$root/build-fuzz"

bash "$root/scripts/install-deps.sh"
if [ ! -f "$build/CMakeCache.txt" ]; then
  CC=clang CXX=clang++ cmake -S "$root" -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    -DBML_FUZZ=ON -DBML_BUILD_TESTS=OFF -DBML_MODULES="core;bodies;sensors" >/dev/null
fi
cmake --build "$build" -j "$(nproc)" --target "${targets[@]/#/fuzz_}"

# Any sanitizer report ends the run as a finding (UBSan would otherwise print and go on).
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export ASAN_OPTIONS="abort_on_error=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
mkdir -p "$build/artifacts"
for t in "${targets[@]}"; do
  work="$build/corpus/$t"
  mkdir -p "$work"
  cp -n "$root/tests/fuzz/corpus/$t/"* "$work/" 2>/dev/null || true
  echo "fuzz $t: ${seconds}s"
  log="$build/fuzz_$t.log"
  status=0
  "$build/tests/fuzz/fuzz_$t" "$work" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -max_len=65536 -artifact_prefix="$build/artifacts/$t-" -print_final_stats=1 >"$log" 2>&1 || status=$?
  grep -E "^(stat::|#[0-9]+ +DONE|==[0-9]+== ?ERROR|SUMMARY|terminate|  what)|runtime error" "$log" || true
  [ "$status" -eq 0 ] || { echo "fuzz $t: FAILED with status $status (log $log, reproducer in $build/artifacts)"; exit 1; }
done
