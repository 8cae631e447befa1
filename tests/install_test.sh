#!/usr/bin/env bash
# `cmake --install` into a scratch prefix, then a separate project built against it as a user
# would build one (tests/consumer/: find_package(ironfit) -> ironfit::ironfit), and the same
# program built again from the pkg-config file alone. Both run on bundled recordings and must
# give exactly the numbers and the calibration file of `ironfit fit --json` from the build tree;
# the installed binary must run from the prefix and find the installed magnetic model.
#   tests/install_test.sh BUILD_DIR
set -euo pipefail
build=$(cd "$1" && pwd)
source_dir=$(cd "$(dirname "$0")/.." && pwd)
scratch=$(mktemp -d "${TMPDIR:-/tmp}/ironfit-install.XXXXXX")
trap 'rm -rf "$scratch"' EXIT
prefix=$scratch/prefix
fail() { echo "install_test: $*" >&2; exit 1; }

cmake --install "$build" --prefix "$prefix" >"$scratch/install.log" \
  || { cat "$scratch/install.log"; fail "cmake --install failed"; }
for file in bin/ironfit include/ironfit/ironfit.h share/ironfit/magnetic/wmm2025.wmm; do
  [ -e "$prefix/$file" ] || fail "the prefix has no $file"
done
library=$(find "$prefix" -name 'libironfit.so' | head -n 1)
[ -n "$library" ] || fail "the prefix has no libironfit.so"
libdir=$(dirname "$library")
# Only the public interface is exported: no symbol of the layers' internals.
if nm -D --defined-only "$libdir/libironfit.so" | c++filt | grep -v ' ironfit::api::' \
    | grep ' ironfit::'; then
  fail "libironfit.so exports internal symbols (library/exports.map)"
fi

# The consumer project, from the installed CMake package only.
cmake -S "$source_dir/tests/consumer" -B "$scratch/consumer" -G Ninja -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_PREFIX_PATH="$prefix" -DIRONFIT_EXAMPLE="$source_dir/docs/examples/calibrate.cc" \
  >"$scratch/configure.log" || { cat "$scratch/configure.log"; fail "the consumer's configure failed"; }
cmake --build "$scratch/consumer" >"$scratch/build.log" \
  || { cat "$scratch/build.log"; fail "the consumer's build failed"; }
# The same program from the pkg-config file alone.
PKG_CONFIG_PATH="$libdir/pkgconfig" c++ -std=c++17 -o "$scratch/consumer_pc" \
  "$source_dir/tests/consumer/consumer.cc" $(PKG_CONFIG_PATH="$libdir/pkgconfig" pkg-config \
  --cflags --libs ironfit) -Wl,-rpath,"$libdir" || fail "the build with pkg-config failed"

# Each case: a recording and its options, as NAME=VALUE for the consumer and --NAME=VALUE for
# the command line.
run_case() {  # run_case NAME SAMPLES [NAME=VALUE ...]
  local name=$1 samples=$2; shift 2
  local flags=() option
  for option in "$@"; do flags+=("--$option"); done
  local status=0 cli_status=0
  (cd "$scratch" && "$build/ironfit" fit "${flags[@]}" --json="$name.cli.json" "$samples" \
    >/dev/null 2>&1) || cli_status=$?
  for program in "$scratch/consumer/consumer" "$scratch/consumer_pc"; do
    status=0
    (cd "$scratch" && "$program" "$samples" "$name.lib.json" "$@" >"$name.numbers" 2>"$name.err") \
      || status=$?
    [ "$status" = "$cli_status" ] \
      || fail "$name: $(basename "$program") exits $status, ironfit fit $cli_status: $(cat "$scratch/$name.err")"
    /usr/bin/python3 "$source_dir/tests/consumer/compare.py" "$scratch/$name.cli.json" \
      "$scratch/$name.lib.json" "$scratch/$name.numbers" || fail "$name: $(basename "$program") differs"
  done
  echo "install_test: $name: the library's numbers and file are the command line's (exit $cli_status)"
}
run_case ak8963 "$source_dir/datasets/wwr-magcal/samples.csv" sensor=ak8963
run_case motioncal "$source_dir/datasets/wwr-magcal-motioncal/board.log"
run_case ulog_two_imus "$source_dir/datasets/px4-ulog/sample_px4_events.ulg"
run_case located "$source_dir/datasets/wwr-magcal/samples.csv" sensor=ak8963 \
  location=45.07,7.69,240 date=2026-06-01

# A refusal is a Status with the command line's exit status and message, never an exception.
refused() {  # refused NAME SAMPLES NAME=VALUE...: both refuse it alike.
  local name=$1 samples=$2; shift 2
  local flags=() option status=0 cli_status=0
  for option in "$@"; do flags+=("--$option"); done
  "$build/ironfit" fit "${flags[@]}" "$samples" >/dev/null 2>"$scratch/$name.cli.err" || cli_status=$?
  "$scratch/consumer/consumer" "$samples" "$scratch/$name.json" "$@" >/dev/null     2>"$scratch/$name.lib.err" || status=$?
  [ "$cli_status" -ne 0 ] && [ "$status" = "$cli_status" ]     || fail "$name: the consumer exits $status, ironfit fit $cli_status"
  local cli_message lib_message
  cli_message=$(grep -m1 '^ironfit: ' "$scratch/$name.cli.err" | sed 's/^ironfit: //')
  lib_message=$(sed 's/^consumer: //' "$scratch/$name.lib.err")
  [ "$cli_message" = "$lib_message" ]     || fail "$name: the library says '$lib_message', the command line '$cli_message'"
  [ ! -e "$scratch/$name.json" ] || fail "$name: a refused run wrote its calibration file"
  echo "install_test: $name: refused alike (exit $status): $lib_message"
}
refused bad_value "$source_dir/datasets/wwr-magcal/samples.csv" field_ut=48uT
refused missing_file "$scratch/no-such-file.csv" sensor=ak8963
refused unknown_sensor "$source_dir/datasets/wwr-magcal/samples.csv" sensor=hmc9999

# The installed binary, from the prefix, with the installed model.
"$prefix/bin/ironfit" --version | grep -q "^ironfit $(sed -n 's/^project(ironfit VERSION \([0-9.]*\).*/\1/p' \
  "$source_dir/CMakeLists.txt")\$" || fail "the installed binary's --version is not the project's"
"$prefix/bin/ironfit" field --location=45.07,7.69,240 --date=2026-06-01 >/dev/null \
  || fail "the installed binary does not find the installed magnetic model"
"$scratch/consumer/calibrate" "$source_dir/datasets/wwr-magcal/samples.csv" ak8963 \
  >"$scratch/example.out" || fail "docs/library.md's program failed"
# docs/library.md shows that program as it is, and what it prints.
/usr/bin/python3 - "$source_dir/docs/library.md" "$source_dir/docs/examples/calibrate.cc" \
    "$scratch/example.out" <<'PYTHON' || fail "docs/library.md does not show the program or its output"
import re, sys
page, program, output = (open(path, encoding="utf-8").read() for path in sys.argv[1:4])
code = re.search(r"<!-- example-cpp: begin -->\n```cpp\n(.*?)```\n", page, re.DOTALL)
shown = re.search(r"<!-- example-cpp-output: begin -->\n```\n\$ [^\n]*\n(.*?)```\n", page, re.DOTALL)
sys.exit(0 if code and shown and code.group(1) == program and shown.group(1) == output else 1)
PYTHON
echo "install_test: ok"
