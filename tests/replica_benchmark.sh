#!/usr/bin/env bash
# Requests per second of 1, 2 and 3 `ironfit serve` replicas on one PostgreSQL, behind nginx
# with packaging/nginx-replicas.conf, for 2,000-sample AK8963 calibrations from CLIENTS clients
# on keep-alive connections (tests/service_benchmark.cc's load), and one replica without the
# balancer for nginx's own cost. The figures of docs/service.md, "Many replicas on one
# PostgreSQL". Every replica, nginx and PostgreSQL share this machine's cores.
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

uri=$(postgres_createdb direct)
replica_start "$uri" direct
echo "1 replica, no balancer:"
"$build/tests/service_benchmark" "${REPLICA_PORTS[0]}" "$requests" "$clients" 2000
replicas_stop

for n in $counts; do
  uri=$(postgres_createdb "replicas_$n")
  for i in $(seq "$n"); do replica_start "$uri" "replicas_${n}_$i"; done
  balancer_start "${REPLICA_PORTS[@]}"
  echo "$n replica(s) behind nginx:"
  "$build/tests/service_benchmark" "$BALANCER_PORT" "$requests" "$clients" 2000
  balancer_stop
  replicas_stop
done
