#!/usr/bin/env bash
# The sanitizer job: builds the command line, the test suite and the fuzz targets with
# clang under AddressSanitizer and UndefinedBehaviorSanitizer into its own build directory,
# runs the whole test suite there (it replays every saved fuzz regression), then each fuzz
# target for a bounded time on a scratch copy of its seed corpus. Any sanitizer report, test
# failure, regression or new fuzzer finding fails the job; known open findings (fuzz/open/) are
# listed.
#
#   tests/sanitize.sh [BUILD_DIR]       default build-asan (ignored by git: /build*/)
#   FUZZ_SECONDS=300 tests/sanitize.sh  fuzz longer (default 60 s a target; 0 skips fuzzing)
#
# Needs clang and its sanitizer and libFuzzer runtimes (Debian 12: clang, libclang-rt-14-dev).
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
build=${1:-build-asan}
fuzz_seconds=${FUZZ_SECONDS:-60}
# As fuzz/targets.cmake names them.
fuzzers=($(sed -n 's/^set(IRONFIT_FUZZ_TARGETS \(.*\))$/\1/p' fuzz/targets.cmake))
# Input size limits: samples files of a few hundred rows keep a fit at milliseconds; the
# calibration files that `fit --json` writes are 4-8 KB.
declare -A max_len=([samples_csv_fuzzer]=4096 [calibration_file_fuzzer]=16384
                    [fit_pipeline_fuzzer]=4096 [motioncal_fuzzer]=4096 [ulog_fuzzer]=4096)

# -O1: fast enough to run the suite, and frames stay readable. No NDEBUG (RelWithDebInfo's
# default flags are replaced), so Eigen's index assertions and glog's DCHECKs are on too, and
# _GLIBCXX_ASSERTIONS bounds-checks std::vector and std::string indexing, which ASan misses
# within a vector's spare capacity. -fno-sanitize-recover=all makes any UBSan report fatal;
# float-cast-overflow (a double beyond the range of the integer it is cast to) is undefined
# behaviour but not in clang's "undefined" group.
# -gline-tables-only: a report's frames keep their file and line, without the full debug
# information (a sixth of the build's time). The suite's own files are built at -O0 (a third of
# -O1's compile time under the sanitizers; they call into the libraries, which stay at -O1).
# -Wno-pass-failed: at -O1 and with ASan's instrumentation clang does not vectorise the loops
# marked `omp simd` and says so for each; that is this build's flags, not the code.
sanitize="-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all"
sanitize+=" -fno-omit-frame-pointer"
start=$SECONDS
cmake -S . -B "$build" -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DCMAKE_CXX_FLAGS="$sanitize -D_GLIBCXX_ASSERTIONS -Wno-pass-failed" \
  -DCMAKE_CXX_FLAGS_RELWITHDEBINFO="-O1 -gline-tables-only" -DIRONFIT_TEST_OPTIMIZATION=-O0 \
  -DIRONFIT_FUZZ=ON
# What the suite and the fuzzing run, not the benchmarks and report tools (they are dev tools,
# and their build under the sanitizers cost a minute of CI's 30).
targets=(ironfit ironfit_tests)
for fuzzer in "${fuzzers[@]}"; do targets+=("$fuzzer" "${fuzzer}_replay"); done
cmake --build "$build" --target "${targets[@]}"
echo "sanitize: build took $((SECONDS - start)) s"

# Every report is fatal and shows its stack. Leaks are detected, with no suppressions: what
# glog and Ceres keep until exit stays reachable from their globals, which LeakSanitizer does
# not count as a leak (the suite and the fuzzers run clean), so any report is a real leak.
asan="halt_on_error=1:abort_on_error=1:detect_leaks=1:detect_stack_use_after_return=1"
asan+=":strict_string_checks=1:check_initialization_order=1:strict_init_order=1"
export ASAN_OPTIONS=$asan
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"

# Tests write fixed names under testing::TempDir(): a private TEST_TMPDIR keeps another run
# of the suite on the same machine (another build, another user) from racing with this one, and
# each test process makes its own directory inside it (tests/test_main.cc), so the tests run two
# at a time like the README's command (many wait on a simulated board streaming in real time).
test_tmp=$(mktemp -d "${TMPDIR:-/tmp}/ironfit-tests.XXXXXX")
export TEST_TMPDIR=$test_tmp
start=$SECONDS
# The docs test compares the documents' sample outputs with what this build prints; they are
# the Release build's output (the README's test command checks them), and clang's code gives
# other last digits in synth's noise and the fits after it, so it is left out here.
# The package tests (label package: the install, the Debian package, the Python module) test
# what is installed and how, not the code's memory: the Release build's suite runs them, and
# this build makes neither the module nor a package.
# The two tests of an uncertainty's honesty repeat one fit 50 times each to measure a
# statistic; the Release suite runs them, and here the same code runs in the tests of one fit
# (EllipsoidFitTest.EveryModelOnItsOwnDataWithinFourSigma, AccelAlignmentTest.Recovers...):
# under the sanitizers they were 41 s of the suite's 250.
statistics='^(AccelAlignmentTest.RotationUncertaintyIsHonestOverFiftySeeds|EllipsoidFitTest.StandardErrorsAreHonest)$'
ctest --test-dir "$build" -j2 --output-on-failure -E "^docs\$|$statistics" -LE package
echo "sanitize: test suite took $((SECONDS - start)) s"
unset TEST_TMPDIR
rm -rf "$test_tmp"

# Saved reproducers of past findings (fuzz/regressions/) ran in the test suite above, each
# through its target's checks under the sanitizers (ctest's fuzz_regressions.<target>).

# Reproducers of findings not fixed yet (fuzz/open/README.md: what, and whose file): reported
# on every run, not failed on, so that the job stays a gate for everything else. Once one
# passes it moves to fuzz/regressions/, where it fails the job again if it comes back.
for fuzzer in "${fuzzers[@]}"; do
  for input in "$root/fuzz/open/$fuzzer"/*; do
    [ -e "$input" ] || continue
    if "$build/fuzz/$fuzzer" -runs=1 "$input" >/dev/null 2>&1; then
      echo "sanitize: open finding now passes, move it to fuzz/regressions/$fuzzer/: $input"
    else
      echo "sanitize: still open: $fuzzer ${input#"$root/"}"
    fi
  done
done

if [ "$fuzz_seconds" -gt 0 ]; then
  # The seed corpus is copied to a scratch directory: the fuzzer adds the inputs it finds
  # interesting to its corpus directory, and the repository's must stay as committed. Crash
  # inputs land there too (-artifact_prefix); the directory is kept when something is found.
  scratch=$(mktemp -d "${TMPDIR:-/tmp}/ironfit-fuzz.XXXXXX")
  # One fuzzer per core at a time: each is single-threaded, and the job must stay within CI's
  # 30 minutes (five one after another took 300 s of it).
  jobs=$(nproc)
  run_fuzzer() {  # run_fuzzer NAME: its exit status in $scratch/NAME/status.
    local fuzzer="$1" status=0
    "$build/fuzz/$fuzzer" -max_total_time="$fuzz_seconds" -max_len="${max_len[$fuzzer]}" \
      -timeout=10 -rss_limit_mb=2048 -dict="$root/fuzz/dicts/$fuzzer.dict" -print_final_stats=1 \
      -artifact_prefix="$scratch/$fuzzer/" "$scratch/$fuzzer/corpus" >"$scratch/$fuzzer/log" 2>&1 \
      || status=$?
    echo "$status" >"$scratch/$fuzzer/status"
  }
  for fuzzer in "${fuzzers[@]}"; do
    mkdir -p "$scratch/$fuzzer/corpus"
    cp "$root/fuzz/corpus/$fuzzer"/* "$scratch/$fuzzer/corpus/"
    while [ "$(jobs -rp | wc -l)" -ge "$jobs" ]; do wait -n || true; done
    echo "sanitize: fuzzing $fuzzer for $fuzz_seconds s"
    run_fuzzer "$fuzzer" &
  done
  wait
  found=0
  for fuzzer in "${fuzzers[@]}"; do
    if [ "$(cat "$scratch/$fuzzer/status")" != 0 ]; then
      tail -n 60 "$scratch/$fuzzer/log"
      echo "sanitize: $fuzzer found a problem; its input and log are in $scratch/$fuzzer/" >&2
      found=1
      continue
    fi
    grep -E "^stat::number_of_executed_units|^stat::average_exec_per_sec|^stat::new_units_added" \
      "$scratch/$fuzzer/log" | sed "s/^/sanitize: $fuzzer /"
  done
  [ "$found" -eq 0 ] || exit 1
  rm -rf "$scratch"
fi
echo "sanitize: ok"
