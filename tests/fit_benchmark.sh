#!/usr/bin/env bash
# Speed of the whole `ironfit fit` run against the floor (tests/csv_floor.cc: one pass of
# std::from_chars over the same file, keeping only min and max), on synthetic AK8963 counts.
# Prints, per size, the best of REPEATS wall times of each, their ratio, and ironfit's peak
# resident memory.
#   tests/fit_benchmark.sh [BUILD_DIR] [SIZES...]      (default: build 1000 100000 1000000 10000000)
set -euo pipefail
build=${1:-build}
# The floor is a development tool, outside the default build (tests/CMakeLists.txt).
cmake --build "$build" --target csv_floor ironfit >/dev/null
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(1000 100000 1000000 10000000)
repeats=${REPEATS:-5}
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT

best() {  # best wall seconds (of $repeats runs) and the peak resident KB of that run
  local best_s=999999 best_kb=0 start end s kb
  for _ in $(seq "$repeats"); do
    start=$EPOCHREALTIME
    /usr/bin/time -f "%M" -o "$dir/peak" "$@" >/dev/null 2>&1 || true
    end=$EPOCHREALTIME
    s=$(awk -v a="$start" -v b="$end" 'BEGIN{printf "%.4f", b-a}')
    read -r kb <"$dir/peak"
    if awk -v a="$s" -v b="$best_s" 'BEGIN{exit !(a<b)}'; then best_s=$s; best_kb=$kb; fi
  done
  echo "$best_s $best_kb"
}

printf "%10s %10s %10s %8s %12s\n" samples floor_s fit_s ratio fit_peak_MB
for n in "${sizes[@]}"; do
  csv="$dir/samples_$n.csv"
  "$build/ironfit" synth --samples="$n" --sensor=ak8963 --asa=176,178,165 \
      --axis_scales=1.15,1,0.9 --rotation_deg=20,-30,45 --outlier_fraction=0.01 \
      --output="$csv" >/dev/null
  read -r floor_s _ < <(best "$build/tests/csv_floor" "$csv")
  read -r fit_s fit_kb < <(best "$build/ironfit" fit --sensor=ak8963 --asa=176,178,165 "$csv")
  ratio=$(awk -v a="$fit_s" -v b="$floor_s" 'BEGIN{ if (b > 0) printf "%.2f", a/b; else print "-" }')
  printf "%10s %10s %10s %8s %12.1f\n" "$n" "$floor_s" "$fit_s" "$ratio" "$(awk -v k="$fit_kb" 'BEGIN{print k/1024}')"
done
