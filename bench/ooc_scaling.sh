#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# The out-of-core scale curve (issue 6): `qlod build IN -o OUT.glb --memory M --scratch DIR --json` under
# ../shared/tools/memcap M (page cache and mapped pages count) and /usr/bin/time -v, at sizes from 1e5 to
# 4e7 quads, one table row per input:
#   input quads wall_s cpu_s wall_us_per_quad cpu_us_per_quad peak major_faults store/cap path ingest_s
#   ingest_MB/s cat_MB/s ingest/cat
# The same budget for every size (default 128M). Path: "in core" when the whole in-core command fits
# (read, simplify in memory; like the out-of-core path no smoothing and no Hausdorff measure: --no-smooth
# --no-hausdorff on every run; before session 13 --hausdorff-samples 1000, which on the in-core rows measured
# 1,000 samples a side plus every vertex); else the input streams into scratch files, and
# "mapped" when its working set fits (simplify() in core on the mapped store from the start), "blocks"
# when block passes run first.
# store/cap is the in-core store's bytes (--json out_of_core.in_core_store_bytes) over the cap. Ingest
# throughput: stream_ingest's seconds in that same capped build (--json out_of_core.ingest_seconds)
# against `cat FILE > /dev/null` on the same file, warm in the page cache (the median of 3; the input
# is warm for the build too); "-" on the in-core path.
# Inputs (made here when missing, never committed; Catmull-Clark splits by qlod_bench_qms --split):
#   blub_s2.ply      quad/blub_quadrangulated.obj split twice           113,664 quads
#   dragon_res2_s1   tri/dragon_vrip_res2.ply split once                607,560 quads
#   dragon_split1    tri/dragon_vrip.ply split once (make_inputs.sh)  2,614,242 quads
#   dragon_split2    split twice (make_inputs.sh --second)            ~10.5M quads
#   dragon_split3    three times (make_inputs.sh --third)             ~41.8M quads
# Usage: nice -n 10 bench/ooc_scaling.sh [BUILD_DIR]      (BUILD_DIR default: build beside this script)
# Environment: MEMORY (128M), ONLY (space-separated input names, default all five), REUSE=1 (print the
# rows whose NAME.log and NAME.json are already in the output directory instead of running them again),
# QLOD_BENCH_DIR (/tmp/qlod-bench). Logs and outputs in $QLOD_BENCH_DIR/scale/; the table on stdout, then
# the curve's shape: max / min of the CPU and wall time per quad, and the slope of a least-squares line of
# log(time per quad) against log(quads) (0: flat; 0.1: time per quad x1.8 over the 368x of the five inputs).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
mem=${MEMORY:-128M}
dir=${QLOD_BENCH_DIR:-/tmp/qlod-bench}
models=${QLOD_MODELS:-$here/../shared/models}
memcap=$here/../shared/tools/memcap
qlod=$build/qlod
split=$build/qlod_bench_qms
names=${ONLY:-"blub_s2 dragon_res2_s1 dragon_split1 dragon_split2 dragon_split3"}
[ -x "$qlod" ] || { echo "ooc_scaling.sh: $qlod not built" >&2; exit 1; }
out=$dir/scale
mkdir -p "$out"

make_input() {  # NAME -> path of the input, made when missing
  local n=$1 f=$dir/$1.ply
  if [ ! -f "$f" ]; then
    [ -x "$split" ] || { echo "ooc_scaling.sh: $split not built" >&2; exit 1; }
    case $n in
      blub_s2) "$split" --split "$models/quad/blub_quadrangulated.obj" "$f" --times 2 >&2 ;;
      dragon_res2_s1) "$split" --split "$models/tri/dragon_vrip_res2.ply" "$f" --times 1 >&2 ;;
      dragon_split1) QLOD_BENCH_DIR=$dir "$here/bench/make_inputs.sh" "$build" >&2 ;;
      dragon_split2) QLOD_BENCH_DIR=$dir "$here/bench/make_inputs.sh" --second "$build" >&2 ;;
      dragon_split3) QLOD_BENCH_DIR=$dir "$here/bench/make_inputs.sh" --third "$build" >&2 ;;
      *) echo "ooc_scaling.sh: unknown input $n" >&2; exit 1 ;;
    esac
  fi
  echo "$f"
}

cat_seconds() {  # median wall seconds of 3 warm `cat FILE > /dev/null`
  local f=$1 i t0 t1
  cat "$f" > /dev/null
  for i in 1 2 3; do
    t0=$EPOCHREALTIME; cat "$f" > /dev/null; t1=$EPOCHREALTIME
    awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f\n", b - a }'
  done | sort -g | sed -n 2p
}

printf '%-15s %10s %8s %8s %8s %8s %7s %8s %8s %-7s %8s %8s %8s %6s\n' input quads wall_s cpu_s wall_us/q \
  cpu_us/q peak major store/cap path ingest_s ing_MB/s cat_MB/s ratio
rows=$out/rows.txt
: > "$rows"
for n in $names; do
  f=$(make_input "$n")
  mb=$(awk -v b="$(stat -L -c %s "$f")" 'BEGIN { printf "%.3f", b / 1048576 }')
  cs=$(cat_seconds "$f")
  log=$out/$n.log json=$out/$n.json
  if [ "${REUSE:-0}" = 1 ] && [ -s "$log" ] && [ -s "$json" ]; then
    :  # the row from an earlier run of the same command (its log and --json kept in $out)
  elif rm -rf "$out"/qlod-scratch-* && ! /usr/bin/time -v "$memcap" "$mem" "$qlod" build "$f" -o "$out/$n.glb" --memory "$mem" --scratch "$out" \
      --no-smooth --no-hausdorff --json > "$json" 2> "$log"; then
    echo "$n: failed, see $log" >&2; tail -3 "$log" >&2; continue
  fi
  rm -f "$out/$n.glb"
  python3 - "$n" "$log" "$json" "$mem" "$mb" "$cs" <<'EOF' | tee -a "$rows"
import json, re, sys
name, log, js, mem, mb, cs = sys.argv[1:]
text = open(log).read()
def field(pat):
    m = re.search(pat, text)
    return m.group(1) if m else None
w = field(r"Elapsed \(wall clock\) time.*: (\S+)")
parts = [float(x) for x in w.split(":")]
wall = parts[-1] + 60 * parts[-2] + (3600 * parts[-3] if len(parts) == 3 else 0)
cpu = float(field(r"User time \(seconds\): (\S+)")) + float(field(r"System time \(seconds\): (\S+)"))
major = int(field(r"Major \(requiring I/O\) page faults: (\d+)"))
peak = field(r"memcap: limit=\S+ peak=(\S+)")
j = json.load(open(js))
q = j["input_quads"]
units = {"K": 1 << 10, "M": 1 << 20, "G": 1 << 30}
cap = float(mem[:-1]) * units[mem[-1].upper()] if mem[-1].upper() in units else float(mem)
ooc = j.get("out_of_core")
if ooc:
    ratio = "%.2f" % (ooc["in_core_store_bytes"] / cap)
    ing = ooc["ingest_seconds"]
    ing_s, ing_r = "%.2f" % ing, "%.1f" % (float(mb) / ing)
    rel = "%.3f" % (float(cs) / ing)
    path = "blocks" if ooc["block_passes"] > 0 else "mapped"
else:
    ratio, ing_s, ing_r, rel, path = "-", "-", "-", "-", "in core"
print("%-15s %10d %8.1f %8.1f %8.2f %8.2f %7s %8d %8s %-7s %8s %8s %8.1f %6s" % (
    name, q, wall, cpu, 1e6 * wall / q, 1e6 * cpu / q, peak, major, ratio, path, ing_s, ing_r, float(mb) / float(cs), rel))
EOF
done
python3 - "$rows" <<'EOF'
import math, sys
rows = [l.split() for l in open(sys.argv[1]) if l.strip()]
if len(rows) >= 2:
    n = [math.log(float(r[1])) for r in rows]
    for col, what in ((5, "CPU"), (4, "wall")):
        t = [float(r[col]) for r in rows]
        y = [math.log(v) for v in t]
        mx, my = sum(n) / len(n), sum(y) / len(y)
        slope = sum((a - mx) * (b - my) for a, b in zip(n, y)) / sum((a - mx) ** 2 for a in n)
        print("%s us/quad: max / min %.2f, log-log slope %+.3f" % (what, max(t) / min(t), slope))
EOF
