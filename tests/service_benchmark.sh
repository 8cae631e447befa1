#!/usr/bin/env bash
# Throughput and latency of `ironfit serve` for 2,000-sample AK8963 calibrations, as a station
# sees them (8 clients on keep-alive connections; every request fits, gates, stores with fsync
# and answers), next to the time the fit itself takes (the server's own /metrics) and what the
# database costs per calibration.
#   tests/service_benchmark.sh [BUILD_DIR=build] [REQUESTS=2000] [CLIENTS=8] [THREADS=0]
set -euo pipefail
build=${1:-build}
# The load generator is a development tool, outside the default build (tests/CMakeLists.txt).
cmake --build "$build" --target service_benchmark ironfit >/dev/null
requests=${2:-2000}
clients=${3:-8}
threads=${4:-0}
dir=$(mktemp -d)
pid=""
cleanup() {
  [ -n "$pid" ] && kill "$pid" 2>/dev/null || true
  rm -rf "$dir"
}
trap cleanup EXIT

"$build/ironfit" serve --port=0 --threads="$threads" --db="$dir/bench.db" >"$dir/stdout" \
  2>"$dir/log" &
pid=$!
for _ in $(seq 100); do
  grep -q 'listening on' "$dir/stdout" 2>/dev/null && break
  sleep 0.1
done
port=$(grep -o 'http://127.0.0.1:[0-9]*' "$dir/stdout" | head -1 | cut -d: -f3)
[ -n "$port" ] || { echo "the server did not start:"; cat "$dir/stdout" "$dir/log"; exit 1; }
head -1 "$dir/stdout"

"$build/tests/service_benchmark" "$port" "$requests" "$clients" 2000

metrics=$(python3 - "$port" <<'PY'
import sys, urllib.request
text = urllib.request.urlopen(f"http://127.0.0.1:{sys.argv[1]}/metrics").read().decode()
series = dict(line.rsplit(" ", 1) for line in text.splitlines() if line and line[0] != "#")
fits = float(series["ironfit_fit_duration_seconds_count"])
print(f"fit (read + calibrate + gates) per request: "
      f"{1000 * float(series['ironfit_fit_duration_seconds_sum']) / fits:.2f} ms mean over {fits:.0f}")
PY
)
echo "$metrics"
kill -TERM "$pid"
wait "$pid" || true
pid=""
bytes=$(stat -c %s "$dir/bench.db")
echo "database: $bytes bytes for $requests calibrations = $((bytes / requests)) bytes each" \
  "(samples as sent, zlib-compressed, plus the calibration JSON and header)"
