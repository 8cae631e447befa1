#!/usr/bin/env bash
# Writes the seed corpora in fuzz/corpus/ again (they are committed; run this only to change
# them). Seeds are small valid and tricky inputs, each under the 4096 bytes the fuzzers run
# with, so that the fuzzers start from every format feature rather than find them by chance.
#   fuzz/make_corpus.sh [BUILD_DIR]     BUILD_DIR holds ironfit (default build)
#
# The CSV and pipeline fuzzers read their options from the first byte (see their sources), so
# each of their seeds is one option byte followed by the file: \x00 is the generic sensor with
# the default columns; \x01 the AK8963 (16-bit), \x03 the LIS2MDL; \x04 adds an IMU column.
set -euo pipefail
cd "$(dirname "$0")/.."
ironfit=${1:-build}/ironfit
csv=fuzz/corpus/samples_csv_fuzzer
cal=fuzz/corpus/calibration_file_fuzzer
fit=fuzz/corpus/fit_pipeline_fuzzer
rm -rf "$csv" "$cal" "$fit"
mkdir -p "$csv" "$cal" "$fit"
scratch=$(mktemp -d)
trap 'rm -rf "$scratch"' EXIT

# seed FILE OPTION_BYTE: the option byte (octal escape for printf), then standard input.
seed() {
  { printf "\\$2"; cat; } >"$1"
}
# Values to two decimals: seeds stay small, and 0.01 µT is below the noise.
round2() {
  awk -F, 'NR == 1 { print; next } { printf "%s%.2f,%.2f,%.2f\n", $4 == "" ? "" : $1 ",", \
    $(NF - 2), $(NF - 1), $NF }' "$1"
}
# Every n-th data row of a dataset, so that a few hundred samples still span the sphere.
thin() {
  awk -v n="$2" -v max="$3" 'NR == 1 || (NR % n == 0 && ++k <= max)' "$1"
}

# The CSV reader: the bundled recordings' first lines, then one seed per format feature.
for d in datasets/*/; do
  name=$(basename "$d")
  option=000
  [ "$name" = wwr-magcal ] && option=001  # AK8963 counts.
  head -n 12 "$d/samples.csv" | seed "$csv/$name.csv" "$option"
done
printf '\xEF\xBB\xBFx,y,z\r\n1.5,-2,3e1\r\n-4,5.25,6\r\n' | seed "$csv/bom_crlf.csv" 000
printf 'x;y;z\n1,5;-2,25;3\n4;5;6,125\n' | seed "$csv/semicolon_decimal_comma.csv" 000
printf 'x\ty\tz\n1,5\t2\t3\n' | seed "$csv/tab_decimal_comma.csv" 000
printf '  x   y  z\n 1  2   3\n\t4 5 6\n' | seed "$csv/spaces.csv" 000
printf '# logged by hand\n\nt,"mx","my","mz"\n0,"1",2,3\n# pause\n\n1,+4,-5,6.\n' |
  seed "$csv/comments_quotes_aliases.csv" 000
printf 'imu,x,y,z\na,1,2,3\nb,4,5,6\na,7,8,9\n' | seed "$csv/imu_column.csv" 004
printf 'x,y,z,hofl\n100,-200,300,0\n32760,0,0,1\n' | seed "$csv/hofl.csv" 001
printf 'x,y,z,st2\n100,-200,300,16\n-8190,1,2,24\n' | seed "$csv/st2_14bit.csv" 002
printf 'mx,my,mz\n1,2,3\n' | seed "$csv/columns_named.csv" 200  # --columns=mz,mx,my
printf 'x,y,z\n1,2\n' | seed "$csv/missing_field.csv" 000
printf 'x,y,z\n1,2,nan\n' | seed "$csv/not_finite.csv" 000
printf 'x,y,z\n1,2,1e999\n' | seed "$csv/out_of_range.csv" 000
printf '1,2,3\n4,5,6\n' | seed "$csv/no_header.csv" 000

# The pipeline: small files that calibrate, with each sensor, and ones that cannot.
"$ironfit" synth --samples=150 --seed=1 --output="$scratch/generic_full.csv"
round2 "$scratch/generic_full.csv" >"$scratch/generic.csv"
seed "$fit/generic.csv" 000 <"$scratch/generic.csv"
"$ironfit" synth --samples=120 --seed=2 --sensor=ak8963 --ak8963_bits=14 --asa=176,178,165 \
  --saturated_fraction=0.05 --outlier_fraction=0.05 --output="$scratch/ak8963.csv"
seed "$fit/ak8963_asa.csv" 002 <"$scratch/ak8963.csv"
"$ironfit" synth --samples=120 --seed=3 --sensor=lis2mdl --coverage=hemisphere \
  --output="$scratch/lis2mdl.csv"
seed "$fit/lis2mdl_hemisphere.csv" 003 <"$scratch/lis2mdl.csv"
"$ironfit" synth --samples=60 --seed=4 --coverage=plane --output="$scratch/plane.csv"
"$ironfit" synth --samples=60 --seed=5 --output="$scratch/second.csv"
{
  echo "imu,x,y,z"
  round2 "$scratch/plane.csv" | tail -n +2 | sed 's/^/flat,/'
  round2 "$scratch/second.csv" | tail -n +2 | sed 's/^/good,/'
} >"$scratch/two_imus.csv"
seed "$fit/two_imus_one_flat.csv" 004 <"$scratch/two_imus.csv"
thin datasets/wwr-magcal/samples.csv 9 120 | seed "$fit/wwr_thinned.csv" 001
thin datasets/ckexplorer-lsm9ds1/samples.csv 97 120 | seed "$fit/ckexplorer_thinned.csv" 000
printf 'x,y,z\n1,0,0\n-1,0,0\n0,1,0\n0,-1,0\n0,0,1\n0,0,-1\n' | seed "$fit/six_points.csv" 000
for f in "$fit"/*; do
  [ "$(wc -c <"$f")" -le 4096 ] || { echo "make_corpus: $f is over 4096 bytes" >&2; exit 1; }
done

# The calibration file: what `ironfit fit --json` writes for those files, and a few variants.
# The JSON is written whatever the exit status (an IMU that failed is in it with its error).
fit_json() {
  local json=$1
  shift
  "$ironfit" fit --json="$json" "$@" >/dev/null 2>&1 || true
  [ -s "$json" ] || { echo "make_corpus: no $json" >&2; exit 1; }
}
fit_json "$cal/generic.json" "$scratch/generic.csv"
fit_json "$cal/ak8963_asa.json" --sensor=ak8963 --ak8963_bits=14 --asa=176,178,165 \
  "$scratch/ak8963.csv"
fit_json "$cal/lis2mdl_auto.json" --sensor=lis2mdl --model=auto "$scratch/lis2mdl.csv"
fit_json "$cal/two_imus_one_failed.json" --imu_column=imu --loss=none "$scratch/two_imus.csv"
cat >"$cal/minimal.json" <<'EOF'
{"format": "ironfit.calibration/1", "sensor": {"model": "generic", "input_scale_ut_per_unit": 1},
 "imus": [{"imu": "0", "fit": {"offset_ut": [1, 2, 3],
  "soft_iron": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "radius_ut": 48,
  "outlier_rule": {"calibration": {"offset_ut": [1, 2, 3],
  "soft_iron": [[1, 0, 0], [0, 1, 0], [0, 0, 1]], "radius_ut": 48},
  "residual_space": "measurement", "threshold_ut": null}}}]}
EOF
cat >"$cal/ak8963_14bit_error.json" <<'EOF'
{"format": "ironfit.calibration/1",
 "sensor": {"model": "ak8963", "asa": [0, 255, 128], "bits": 14, "sensitivity_ut_per_lsb": 0.6},
 "input": {"source": "s.csv", "columns": ["mx", "my", "mz"], "imu_column": "id",
           "overflow_column": "st2"},
 "imus": [{"imu": "a", "error": "only 3 usable samples"}]}
EOF
printf '\xEF\xBB\xBF{"format": "ironfit.calibration/2"}' >"$cal/other_version_bom.json"
echo "make_corpus: $(ls "$csv" | wc -l) CSV, $(ls "$fit" | wc -l) pipeline and" \
  "$(ls "$cal" | wc -l) calibration seeds"
