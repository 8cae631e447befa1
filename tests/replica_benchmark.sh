#!/usr/bin/env bash
# Requests per second of 1, 2 and 3 `ironfit serve` replicas on one PostgreSQL, behind nginx
# with packaging/nginx-replicas.conf, for 2,000-sample AK8963 calibrations from CLIENTS clients
# on keep-alive connections (tests/service_benchmark.cc's load), and one replica without the
# balancer for nginx's own cost. The figures of docs/service.md, "Many replicas on one
# PostgreSQL". Every replica, nginx and PostgreSQL share this machine's cores; the CPU time each
# part spent per request is printed beside the rate (the load's own clients are not counted).
#   tests/replica_benchmark.sh [BUILD_DIR=build] [REQUESTS=2000] [CLIENTS=8] [REPLICAS="1 2 3"]
set -euo pipefail
build=$(cd "${1:-build}" && pwd)
requests=${2:-2000}
clients=${3:-8}
counts=${4:-1 2 3}
IRONFIT_SOURCE_DIR=$(cd "$(dirname "$0")/.." && pwd)
IRONFIT_BINARY="$build/ironfit"
# The load generator is a development tool, outside the default build (tests/CMakeLists.txt).
cmake --build "$build" --target service_benchmark ironfit >/dev/null
# shellcheck source=tests/postgres_server.sh
source "$IRONFIT_SOURCE_DIR/tests/postgres_server.sh"
missing=$(postgres_missing)
[ -z "$missing" ] || { echo "replica_benchmark: $missing"; exit 1; }

dir=$(mktemp -d "${TMPDIR:-/tmp}/ironfit_replicas.XXXXXX")
trap postgres_cleanup EXIT
postgres_start "$dir"
echo "$(nproc) cores; PostgreSQL 15 (fsync on, synchronous_commit on) on port $POSTGRES_PORT"

# One load on PORT, and the CPU time each part spent per request meanwhile: requests/s as
# measured depend on what else the machine runs; CPU per request does much less, and 2 cores
# divided by it is what they could serve.
measure() {
  local parts=(replicas postgres) part before=() after=() i total=0
  [ -z "$BALANCER_PORT" ] || parts+=(nginx)
  for part in "${parts[@]}"; do before+=("$(cpu_ms "$part")"); done
  "$build/tests/service_benchmark" "$1" "$requests" "$clients" 2000
  for part in "${parts[@]}"; do after+=("$(cpu_ms "$part")"); done
  local line="CPU per request:"
  for i in "${!parts[@]}"; do
    local us=$(((after[i] - before[i]) * 1000 / requests))
    total=$((total + us))
    line+=" ${parts[i]} $((us / 1000)).$(printf '%03d' $((us % 1000))) ms,"
  done
  echo "$line total $((total / 1000)).$(printf '%03d' $((total % 1000))) ms:" \
    "$(($(nproc) * 1000000 / total)) requests/s on $(nproc) cores at that cost"
}

uri=$(postgres_createdb direct)
replica_start "$uri" direct
echo "1 replica, no balancer:"
measure "${REPLICA_PORTS[0]}"
replicas_stop

for n in $counts; do
  uri=$(postgres_createdb "replicas_$n")
  for i in $(seq "$n"); do replica_start "$uri" "replicas_${n}_$i"; done
  balancer_start "${REPLICA_PORTS[@]}"
  echo "$n replica(s) behind nginx:"
  measure "$BALANCER_PORT"
  balancer_stop
  replicas_stop
done
