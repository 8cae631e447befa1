# Sourced by tests/postgres_test.sh and tests/replica_benchmark.sh (not run by itself): a
# PostgreSQL server in a temporary directory, `ironfit serve` replicas on it, and nginx in front
# of them with packaging/nginx-replicas.conf. PostgreSQL refuses to run as root, so as root the
# server (and nginx, for symmetry) runs as `nobody`. Everything is stopped by postgres_cleanup.
#   postgres_start DIR          initdb + pg_ctl start on a free loopback port; sets
#                               POSTGRES_URI (of database postgres), POSTGRES_CTL (pg_ctl with
#                               its data directory and options, for stop/start)
#   postgres_createdb NAME      prints the URI of a new database NAME
#   replica_start DB_URI NAME   starts `ironfit serve` (IRONFIT_BINARY); appends its port to
#                               REPLICA_PORTS and its pid to REPLICA_PIDS
#   balancer_start PORT...      nginx in front of those ports; sets BALANCER_PORT
#   cpu_ms replicas|postgres|nginx   CPU time (user + system, ms) used so far by those processes
POSTGRES_BIN=${POSTGRES_BIN:-/usr/lib/postgresql/15/bin}
REPLICA_PORTS=()
REPLICA_PIDS=()
BALANCER_PORT=""
_pg_dir=""
_pg_as=()

free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])'
}

# Whether PostgreSQL and nginx are installed; prints what is missing.
postgres_missing() {
  [ -x "$POSTGRES_BIN/initdb" ] && [ -x "$POSTGRES_BIN/pg_ctl" ] ||
    echo "PostgreSQL 15 is not installed ($POSTGRES_BIN/initdb; Debian: apt-get install postgresql)"
  command -v nginx >/dev/null 2>&1 || [ -x /usr/sbin/nginx ] ||
    echo "nginx is not installed (Debian: apt-get install nginx-light)"
}

postgres_start() {
  _pg_dir=$1
  chmod 755 "$_pg_dir"
  if [ "$(id -u)" -eq 0 ]; then
    _pg_as=(runuser -u nobody --)
    chown nobody "$_pg_dir"
  fi
  local port
  port=$(free_port)
  "${_pg_as[@]}" "$POSTGRES_BIN/initdb" -D "$_pg_dir/data" -U ironfit -A trust -E UTF8 \
    --no-sync >"$_pg_dir/initdb.log" 2>&1 || { cat "$_pg_dir/initdb.log"; return 1; }
  POSTGRES_CTL="${_pg_as[*]} $POSTGRES_BIN/pg_ctl -D $_pg_dir/data -l $_pg_dir/postgres.log -o '-c listen_addresses=127.0.0.1 -p $port -k $_pg_dir -c max_connections=200'"
  sh -c "$POSTGRES_CTL -w start" >/dev/null || { cat "$_pg_dir/postgres.log"; return 1; }
  POSTGRES_PORT=$port
  POSTGRES_URI="postgresql://ironfit@127.0.0.1:$port/postgres"
}

postgres_createdb() {
  "$POSTGRES_BIN/createdb" -h 127.0.0.1 -p "$POSTGRES_PORT" -U ironfit "$1"
  echo "postgresql://ironfit@127.0.0.1:$POSTGRES_PORT/$1"
}

replica_start() {
  local out="$_pg_dir/$2.out" port="" _
  "$IRONFIT_BINARY" serve --port=0 --db="$1" >"$out" 2>"$_pg_dir/$2.log" &
  REPLICA_PIDS+=($!)
  for _ in $(seq 200); do
    port=$(grep -o 'http://127.0.0.1:[0-9]*' "$out" 2>/dev/null | head -1 | cut -d: -f3) || true
    [ -n "$port" ] && break
    sleep 0.05
  done
  [ -n "$port" ] || { echo "replica $2 did not start:"; cat "$out" "$_pg_dir/$2.log"; return 1; }
  REPLICA_PORTS+=("$port")
}

# The repository's configuration with the balancer's and the replicas' ports written in: the
# k-th `server` line gets the k-th port, lines beyond the ports given are left out.
balancer_start() {
  local conf_dir="$_pg_dir/nginx"
  mkdir -p "$conf_dir"
  BALANCER_PORT=$(free_port)
  awk -v listen="$BALANCER_PORT" -v ports="$*" '
    BEGIN { n = split(ports, port, " ") }
    /listen 127\.0\.0\.1:8080;/ { sub(/8080/, listen) }
    /^ *server 127\.0\.0\.1:808[1-9] / { if (++k > n) next; sub(/:808[1-9]/, ":" port[k]) }
    { print }' "$IRONFIT_SOURCE_DIR/packaging/nginx-replicas.conf" >"$conf_dir/nginx.conf"
  [ ${#_pg_as[@]} -eq 0 ] || chown -R nobody "$conf_dir"
  "${_pg_as[@]}" nginx -p "$conf_dir" -c "$conf_dir/nginx.conf" -e "$conf_dir/error.log" ||
    { cat "$conf_dir/error.log"; return 1; }
  local _
  for _ in $(seq 100); do
    python3 - "$BALANCER_PORT" <<'PY' 2>/dev/null && return 0
import sys, urllib.request
urllib.request.urlopen(f"http://127.0.0.1:{sys.argv[1]}/healthz", timeout=1)
PY
    sleep 0.05
  done
  echo "nginx did not answer on $BALANCER_PORT:"; cat "$conf_dir/error.log"; return 1
}

# The processes of one part: the replicas started, or PostgreSQL's (nginx's) main process and
# its children. Their CPU time, from /proc (children that ended included: cutime, cstime).
cpu_ms() {
  local pids=() main=""
  case $1 in
    replicas) pids=("${REPLICA_PIDS[@]}") ;;
    postgres) main=$(head -1 "$_pg_dir/data/postmaster.pid") ;;
    nginx) main=$(cat "$_pg_dir/nginx/nginx.pid") ;;
  esac
  if [ -n "$main" ]; then
    pids=("$main")
    mapfile -t -O 1 pids < <(ps -o pid= --ppid "$main")
  fi
  local ticks=0 pid fields
  for pid in "${pids[@]}"; do
    fields=$(sed 's/.*) //' "/proc/${pid// /}/stat" 2>/dev/null) || continue
    ticks=$((ticks + $(echo "$fields" | awk '{print $12 + $13 + $14 + $15}')))
  done
  echo $((ticks * 1000 / $(getconf CLK_TCK)))
}

balancer_stop() {
  [ -n "$BALANCER_PORT" ] && [ -f "$_pg_dir/nginx/nginx.pid" ] &&
    kill "$(cat "$_pg_dir/nginx/nginx.pid")" 2>/dev/null || true
  BALANCER_PORT=""
}

replicas_stop() {
  local pid
  for pid in "${REPLICA_PIDS[@]}"; do kill "$pid" 2>/dev/null || true; done
  for pid in "${REPLICA_PIDS[@]}"; do wait "$pid" 2>/dev/null || true; done
  REPLICA_PIDS=()
  REPLICA_PORTS=()
}

postgres_cleanup() {
  balancer_stop
  replicas_stop
  if [ -n "$_pg_dir" ] && [ -d "$_pg_dir/data" ]; then
    sh -c "$POSTGRES_CTL -m immediate stop" >/dev/null 2>&1 || true
  fi
  [ -z "$_pg_dir" ] || rm -rf "$_pg_dir"
}
