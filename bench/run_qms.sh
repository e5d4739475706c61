#!/bin/sh
# SPDX-License-Identifier: MIT
# Runs every QMS benchmark of issue 3 and prints their tables (markdown, each with its command) at the
# end: quality and fidelity on the shared quad models, speed and memory on the Catmull-Clark split of
# tri/dragon_vrip.ply (made by make_inputs.sh in $QLOD_BENCH_DIR, default /tmp/qlod-bench), scaling from
# 10^4 to 10^7 quads. Logs (the fixed-format lines) go to $QLOD_BENCH_DIR/logs.
# Usage: bench/run_qms.sh [--quick] [--no-build] [--wait-load L] [BUILD_DIR]
#   --quick        fewer Hausdorff samples, scaling up to 10^6, no Hausdorff on the dragon
#   --no-build     use the binaries in BUILD_DIR as they are
#   --wait-load L  before each heavy step wait (at most 30 min) until the 1-minute load average is below L
# The machine's load is printed before each step: on a shared machine compare the CPU figures and ratios.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
quick=0 build=1 wait_load=""
while [ $# -gt 0 ]; do
  case "$1" in
    --quick) quick=1 ;;
    --no-build) build=0 ;;
    --wait-load) wait_load=$2; shift ;;
    -*) echo "usage: $0 [--quick] [--no-build] [--wait-load L] [BUILD_DIR]" >&2; exit 2 ;;
    *) break ;;
  esac
  shift
done
bdir=${1:-$here/build-bench}
dir=${QLOD_BENCH_DIR:-/tmp/qlod-bench}
logs=$dir/logs
mkdir -p "$logs"

if [ "$build" = 1 ]; then
  cmake -S "$here" -B "$bdir" -DCMAKE_BUILD_TYPE=Release >/dev/null
  cmake --build "$bdir" -j2 --target qlod_bench_qms qlod_bench_scaling
fi
qms=$bdir/qlod_bench_qms
scaling=$bdir/qlod_bench_scaling
QLOD_BENCH_DIR=$dir "$here/bench/make_inputs.sh" "$bdir" >/dev/null
dragon=$dir/dragon_split1.ply

step() {  # step NAME: print the load; with --wait-load, wait for it to drop first
  if [ -n "$wait_load" ]; then
    n=0
    while [ "$n" -lt 180 ] && awk -v l="$wait_load" '{ exit !($1 >= l) }' /proc/loadavg; do sleep 10; n=$((n + 1)); done
  fi
  echo "== $1 ($(date -u +%H:%M:%S) UTC, load $(cut -d' ' -f1-3 /proc/loadavg), $(nproc) cores)"
}

if [ "$quick" = 1 ]; then samples=200000 dragon_samples=0 sizes=1e4,3e4,1e5,3e5,1e6
else samples=1000000 dragon_samples=1000000 sizes=1e4,3e4,1e5,3e5,1e6,3e6,1e7; fi

step quality
"$qms" --quality --samples "$samples" | tee "$logs/quality.txt"

step speed
"$qms" --speed "$dragon" --runs 3 --samples "$dragon_samples" | tee "$logs/speed.txt"

step memory
: >"$logs/memory.txt"
for mode in --memory --memory-meshopt; do
  /usr/bin/time -v "$qms" $mode "$dragon" 2>"$logs/time$mode.txt" | tee -a "$logs/memory.txt"
  echo "time_v mode=$mode max_rss_kB=$(awk -F': ' '/Maximum resident/ { print $2 }' "$logs/time$mode.txt")" |
    tee -a "$logs/memory.txt"
done

step scaling
"$scaling" --shape both --sizes "$sizes" --runs 3 --meshopt --file "$dragon" | tee "$logs/scaling.txt"

echo
echo "==================== tables ===================="
for f in quality speed; do
  grep -E '^(####|Command:|\||Hausdorff max|CPU s:)' "$logs/$f.txt" | awk '/^(####|CPU s:|Hausdorff max)/ && NR > 1 { print "" } { print } /^(####|Command:)/ { print "" }'
  echo
done
echo "#### Memory: peak resident bytes per input quad of the chain 1/4, 1/16, 1/64 on $(basename "$dragon")"
echo
echo "Command: \`$qms --memory $dragon\` and \`$qms --memory-meshopt $dragon\` (each a fresh process)"
echo
echo "input: VmRSS after loading, with only what the simplifier takes kept (qlod: the store; meshopt: index"
echo "buffer + positions), minus VmRSS at the start of main; work: VmHWM during the chain (reset by"
echo "/proc/self/clear_refs just before) minus that; core = input + work. No level snapshots are kept."
echo
echo "| simplifier | quads | input B/quad | work B/quad | core B/quad | process max RSS (time -v) |"
echo "|---|---|---|---|---|---|"
awk '
  function val(k,   i, n, a) { n = split($0, a, " "); for (i = 1; i <= n; i++) if (index(a[i], k "=") == 1) return substr(a[i], length(k) + 2); return "" }
  /^memory / { w = val("what"); q = val("quads"); inp = val("input_B_per_quad"); wk = val("work_B_per_quad"); c = val("core_B_per_quad") }
  /^time_v / { printf "| %s | %s | %s | %s | %s | %.0f MB |\n", w, q, inp, wk, c, val("max_rss_kB") / 1024 }
' "$logs/memory.txt"
echo
grep -E '^(####|Command:|\|)' "$logs/scaling.txt" | awk '/^(####|Command:)/ { print; print ""; next } { print }'
