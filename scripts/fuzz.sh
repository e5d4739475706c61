#!/bin/bash
# Builds the libFuzzer targets (fuzz/) with clang-14 and -fsanitize=fuzzer,address,undefined and runs
# each one from the seed corpora of scripts/make_fuzz_corpus.sh:
#   scripts/fuzz.sh [-t SECONDS | -r RUNS] [-s SEED] [-b BUILD_DIR] [TARGET...]
# -t: time per target (default 60), -r: executions per target instead; -s: libFuzzer's random seed
# (default: a new one each run). With -r and -s and an empty corpus a run is reproducible: CI uses that,
# so a CI verdict does not depend on the machine's speed or luck; longer runs without -s search further.
# TARGETs default to all five.
# Each target prints one line "fuzz: TARGET: N executions in S s, corpus C, ok|CRASH"; crashing inputs
# are left in BUILD_DIR/artifacts/TARGET/. Exit status 1 if any target crashed, leaked, hung or failed.
set -eu
ROOT=$(cd "$(dirname "$0")/.." && pwd)
TIME=60 RUNS="" SEED="" BUILD=${QLOD_FUZZ_BUILD:-$ROOT/build-fuzz}
while getopts "t:r:s:b:" o; do
  case $o in
    t) TIME=$OPTARG ;;
    r) RUNS=$OPTARG ;;
    s) SEED=$OPTARG ;;
    b) BUILD=$OPTARG ;;
    *) sed -n 2,11p "$0"; exit 2 ;;
  esac
done
shift $((OPTIND - 1))
TARGETS=${*:-fuzz_obj fuzz_ply fuzz_off fuzz_gltf fuzz_simplify}

# Build: asserts on (-O1 -g, no NDEBUG), ASan + UBSan on the library (QLOD_SANITIZE) plus coverage.
mkdir -p "$BUILD"
cmake -S "$ROOT" -B "$BUILD" -DCMAKE_CXX_COMPILER=clang++-14 -DCMAKE_BUILD_TYPE=Debug \
  -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" -DQLOD_FUZZ=ON -DQLOD_SANITIZE=ON -DQLOD_BUILD_TESTS=OFF \
  -DQLOD_BUILD_BENCH=OFF > "$BUILD/configure.log" 2>&1 || { cat "$BUILD/configure.log"; exit 1; }
# shellcheck disable=SC2086
cmake --build "$BUILD" -j"${QLOD_FUZZ_JOBS:-2}" --target $TARGETS

"$ROOT/scripts/make_fuzz_corpus.sh" "$BUILD/seeds" > /dev/null
export ASAN_OPTIONS=${ASAN_OPTIONS:-detect_leaks=1:abort_on_error=1:allocator_may_return_null=1}
export UBSAN_OPTIONS=${UBSAN_OPTIONS:-print_stacktrace=1:halt_on_error=1}
failed=0
for t in $TARGETS; do
  corpus=$BUILD/corpus/$t artifacts=$BUILD/artifacts/$t/ log=$BUILD/$t.log
  mkdir -p "$corpus" "$artifacts"
  limit=(-max_total_time="$TIME")
  [ -n "$RUNS" ] && limit=(-runs="$RUNS")
  [ -n "$SEED" ] && limit+=(-seed="$SEED")
  dict=()
  [ -f "$ROOT/fuzz/${t#fuzz_}.dict" ] && dict=(-dict="$ROOT/fuzz/${t#fuzz_}.dict")
  # The first corpus folder collects new inputs; the seeds stay as they were written.
  rc=0
  "$BUILD/$t" "${limit[@]}" "${dict[@]}" -max_len=8192 -timeout=20 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$artifacts" "$corpus" "$BUILD/seeds/$t" > "$log" 2>&1 || rc=$?
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$log" | tail -1)
  secs=$(sed -n 's/^Done [0-9]* runs in \([0-9]*\) second.*/\1/p' "$log" | tail -1)
  size=$(find "$corpus" -type f | wc -l)
  if [ "$rc" -eq 0 ]; then
    echo "fuzz: $t: ${execs:-?} executions in ${secs:-?} s, corpus $size, ok"
  else
    failed=1
    echo "fuzz: $t: ${execs:-?} executions, corpus $size, CRASH (exit $rc; log $log, input in $artifacts)"
    grep -E "ERROR|SUMMARY|#[0-9]+ 0x" "$log" | head -30
  fi
done
exit $failed
