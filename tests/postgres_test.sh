#!/usr/bin/env bash
# The PostgreSQL store against a real server (issue 16, item 3): starts PostgreSQL 15 in a
# temporary directory (as `nobody` when run as root), then runs the store's contract tests and
# the two-replica tests of ironfit_tests against it (tests/postgres_store_test.cc,
# tests/postgres_replicas_test.cc), the last of them through nginx with the repository's
# packaging/nginx-replicas.conf in front of two replicas.
#   tests/postgres_test.sh BUILD_DIR
# Exit 77 (skipped) when PostgreSQL or nginx is missing, unless CI is set: then it fails.
set -euo pipefail
build=$(cd "${1:?usage: tests/postgres_test.sh BUILD_DIR}" && pwd)
IRONFIT_SOURCE_DIR=$(cd "$(dirname "$0")/.." && pwd)
IRONFIT_BINARY="$build/ironfit"
# shellcheck source=tests/postgres_server.sh
source "$IRONFIT_SOURCE_DIR/tests/postgres_server.sh"

missing=$(postgres_missing)
if [ -n "$missing" ]; then
  if [ -n "${CI:-}" ]; then
    echo "postgres_test: $missing (CI is set: CI must install it, not skip the test)"
    exit 1
  fi
  echo "postgres_test: skipped: $missing"
  exit 77
fi

dir=$(mktemp -d "${TMPDIR:-/tmp}/ironfit_postgres.XXXXXX")
trap postgres_cleanup EXIT
start=$(date +%s.%N)
postgres_start "$dir"
echo "postgres_test: PostgreSQL on port $POSTGRES_PORT ($(date +%s.%N | awk -v s="$start" '{printf "%.1f", $1 - s}') s)"

# Two replicas on one database behind nginx, for PostgresReplicasTest.BalancedThroughNginx.
balanced_uri=$(postgres_createdb balanced)
replica_start "$balanced_uri" balanced_1
replica_start "$balanced_uri" balanced_2
balancer_start "${REPLICA_PORTS[@]}"
echo "postgres_test: nginx on $BALANCER_PORT before replicas on ${REPLICA_PORTS[*]}"

output="$dir/gtest.out"
status=0
IRONFIT_TEST_POSTGRES_URI="$POSTGRES_URI" IRONFIT_TEST_POSTGRES_CTL="$POSTGRES_CTL" \
  IRONFIT_TEST_BALANCER_PORT="$BALANCER_PORT" IRONFIT_TEST_REPLICA_PORTS="${REPLICA_PORTS[*]}" \
  "$build/tests/ironfit_tests" --gtest_filter='Postgres*' \
  2>&1 | tee "$output" || status=$?
if [ "$status" -ne 0 ]; then
  echo "postgres_test: failed; the ends of PostgreSQL's and nginx's logs:"
  tail -n 20 "$dir/postgres.log" "$dir/nginx/error.log" || true
  exit 1
fi
# Every case must have run here: a skip would mean the server was not reached.
if grep -q '^\[  SKIPPED \]' "$output"; then
  echo "postgres_test: tests were skipped although the server runs"
  exit 1
fi
grep -q '^\[  PASSED  \] [1-9]' "$output"
echo "postgres_test: passed in $(date +%s.%N | awk -v s="$start" '{printf "%.1f", $1 - s}') s"
