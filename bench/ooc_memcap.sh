#!/bin/sh
# SPDX-License-Identifier: MIT
# The out-of-core build proven from outside (issue 6): `qlod build IN -o OUT.glb --memory CAP` under
# ../shared/tools/memcap CAP (page cache and mapped pages count), then the same input in core (no
# --memory), both under /usr/bin/time -v: wall and CPU time, peak memory, major faults, and the ratio of the
# wall and CPU times. Like for like: the in-core run is given --no-smooth and --no-hausdorff, as the
# out-of-core path neither smooths nor measures Hausdorff (before session 13 it measured 1,000 samples a
# side plus every vertex: --hausdorff-samples 1000). The input is /tmp/qlod-bench/dragon_split2.ply
# (10.5M quads; made by bench/make_inputs.sh --second when missing). Run it niced on a shared machine:
#   nice -n 10 bench/ooc_memcap.sh [BUILD_DIR]       (BUILD_DIR default: build-blocks beside this script)
# Environment: CAP (default 128M), MODE (all, ooc or incore), QLOD_BENCH_DIR (default /tmp/qlod-bench),
# INPUT (default $QLOD_BENCH_DIR/dragon_split2.ply; e.g. dragon_split1.ply with CAP=32M).
# Outputs and logs go to $QLOD_BENCH_DIR/ooc/; one summary line per run on stdout.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build-blocks}
cap=${CAP:-128M}
mode=${MODE:-all}
dir=${QLOD_BENCH_DIR:-/tmp/qlod-bench}
in=${INPUT:-$dir/dragon_split2.ply}
qlod=$build/qlod
memcap=$here/../shared/tools/memcap
[ -x "$qlod" ] || { echo "ooc_memcap.sh: $qlod not built" >&2; exit 1; }
if [ ! -f "$in" ]; then
  cmake --build "$build" --target qlod_bench_qms
  QLOD_BENCH_DIR=$dir "$here/bench/make_inputs.sh" --second "$build"
fi
out=$dir/ooc
mkdir -p "$out"

# One line from /usr/bin/time -v's report in LOG: wall, user + system, max RSS, major faults.
summary() {
  awk -v what="$2" '
    /Elapsed \(wall clock\)/ { n = split($NF, t, ":"); wall = (n == 3) ? t[1] * 3600 + t[2] * 60 + t[3] : t[1] * 60 + t[2] }
    /User time/ { user = $NF } /System time/ { sys = $NF }
    /Maximum resident set size/ { rss = $NF } /Major .*page faults/ { maj = $NF }
    /^memcap:/ { cap = $0 }
    END { printf "%s: wall %.1f s, cpu %.1f s (user %.1f, system %.1f), max RSS %.0f MiB, major faults %d%s\n",
                 what, wall, user + sys, user, sys, rss / 1024, maj, cap == "" ? "" : ", " cap }' "$1"
}

if [ "$mode" != incore ]; then
  rm -rf "$out"/qlod-scratch-*
  /usr/bin/time -v "$memcap" "$cap" "$qlod" build "$in" -o "$out/ooc.glb" --memory "$cap" --scratch "$out" --json \
    > "$out/ooc.json" 2> "$out/ooc.log" || { tail -5 "$out/ooc.log" >&2; exit 1; }
  summary "$out/ooc.log" "out of core, memcap $cap, --memory $cap"
  grep -o '"in_core_store_bytes": [0-9]*' "$out/ooc.json" || true
  ls "$out" | grep -c qlod-scratch | sed 's/^/scratch directories left: /'
fi
if [ "$mode" != ooc ]; then
  /usr/bin/time -v "$qlod" build "$in" -o "$out/incore.glb" --no-smooth --no-hausdorff --json \
    > "$out/incore.json" 2> "$out/incore.log" || { tail -5 "$out/incore.log" >&2; exit 1; }
  summary "$out/incore.log" "in core"
fi
