#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Block (out-of-core) quality against in core over several storage orders of the same input (issue 6).
# The worst point of a level (the Hausdorff maximum) is set by a few collapses, and which collapses come
# first among equal keys follows the storage order: the in-core run of the same mesh with its vertices and
# faces shuffled moves its worst point by up to 1.5x. So one pair of runs cannot decide a 10 % criterion;
# this runs both paths on the file order and on ORDERS-1 shuffles (qlod_bench_ooc permute, fixed seeds
# 1, 2, ...), and compares the medians:
#   incore  qlod_bench_ooc incore ORDER.ply   (build_store + simplify() in memory)
#   blocks  qlod_bench_ooc blocks ORDER.ply --memory 32M   (stream_ingest + block_simplify, as qlod build)
#   compare qlod_bench_ooc compare INPUT ... --samples SAMPLES   (against the file-order input)
# Prints per level and order the % ideal, the worst-point, the mean distance and the 99.9th percentile of
# the sampled distances ("q999", hausdorff.h HausdorffSettings::quantile; all relative to the input's
# diagonal) of both paths, then the medians, their ratios, and in core's own spread (max / min over the
# orders), and whether the issue's criteria hold on the medians (% ideal within 2 points, Hausdorff within
# 10 %: on the worst point and on q999, the worst 0.1 % of the samples, which one collapse cannot swing).
# Usage: nice -n 10 bench/ooc_orders.sh [BUILD_DIR]   (default: build beside this script)
# Environment: INPUT (/tmp/qlod-bench/dragon_split1.ply, bench/make_inputs.sh), MEMORY (32M), LEVELS (4),
# ORDERS (4), SAMPLES (1000000), BLOCK_ARGS (more options for the blocks runs, e.g. "--cost-threshold 0"),
# INCORE_ARGS (more options for the in-core runs, e.g. "--rotation-deviation 0.2" with the same in BLOCK_ARGS),
# QLOD_BENCH_DIR (/tmp/qlod-bench; outputs in its orders/ directory, or in OUT_DIR), INCORE_FROM (a
# directory of an earlier run whose in-core outputs i0.. are taken, where it has them, instead of running
# in core again: the in-core path is deterministic, so variants of the block path can share one set of
# in-core runs), COMPARE_ONLY=1 (no runs: measure again the outputs already in OUT_DIR), COMPARE_ARGS (more
# options for compare: "--quad-cut shorter" splits the levels' quads along their shorter diagonal, as the
# glTF writer does, instead of from their first corner).
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
dir=${QLOD_BENCH_DIR:-/tmp/qlod-bench}
input=${INPUT:-$dir/dragon_split1.ply}
mem=${MEMORY:-32M}
levels=${LEVELS:-4}
orders=${ORDERS:-4}
samples=${SAMPLES:-1000000}
bench=$build/qlod_bench_ooc
[ -x "$bench" ] || { echo "ooc_orders.sh: $bench not built" >&2; exit 1; }
[ -f "$input" ] || { echo "ooc_orders.sh: $input missing (bench/make_inputs.sh)" >&2; exit 1; }
out=${OUT_DIR:-$dir/orders}
mkdir -p "$out" "$dir/orders"
name=$(basename "$input" .ply)
for ((k = 0; k < orders; ++k)); do
  in=$input
  if [ "$k" -gt 0 ]; then
    in=$dir/orders/${name}_p$k.ply  # the shuffled inputs are shared by every OUT_DIR
    [ -f "$in" ] || "$bench" permute "$input" "$in" --permute "$k"
  fi
  rm -rf "$out"/qlod-scratch-*
  if [ "${COMPARE_ONLY:-0}" = 1 ]; then
    "$bench" compare "$input" "$out/i$k" "$out/b$k" --levels "$levels" --samples "$samples" ${COMPARE_ARGS:-} > "$out/c$k.txt"
    continue
  fi
  if [ -n "${INCORE_FROM:-}" ] && [ -f "$INCORE_FROM/i$k.txt" ]; then
    if [ "$INCORE_FROM" != "$out" ]; then
      for f in "$INCORE_FROM/i$k".txt "$INCORE_FROM/i${k}"_lod*.ply; do cp "$f" "$out/"; done
    fi
  else
    "$bench" incore "$in" "$out/i$k" --levels "$levels" ${INCORE_ARGS:-} > "$out/i$k.txt"
  fi
  "$bench" blocks "$in" "$out/b$k" --levels "$levels" --memory "$mem" --scratch "$out" ${BLOCK_ARGS:-} > "$out/b$k.txt"
  "$bench" compare "$input" "$out/i$k" "$out/b$k" --levels "$levels" --samples "$samples" ${COMPARE_ARGS:-} > "$out/c$k.txt"
  echo "order $k: $(grep -E '^blocks: wall' "$out/b$k.txt")"
done
python3 - "$out" "$orders" <<'EOF'
import re, statistics, sys
out, orders = sys.argv[1], int(sys.argv[2])
rows = {}  # (level, path) -> list over orders of (ideal, worst, mean, q)
for k in range(orders):
    for line in open("%s/c%d.txt" % (out, k)):
        m = re.match(r"level (\d+) \S*/([ib])\d+: (\d+) quads, ([\d.]+) % ideal, Hausdorff \S+ \(rel ([\d.e-]+)\), "
                     r"mean ([\d.e-]+)(?:, q ([\d.e-]+))?", line)
        if m:
            q = float(m.group(7)) if m.group(7) else float("nan")
            rows.setdefault((int(m.group(1)), m.group(2)), []).append((float(m.group(4)), float(m.group(5)), float(m.group(6)), q))
med = lambda xs: statistics.median(xs)
print("level path    " + "  ".join("order %d: ideal worst mean q999                    " % k for k in range(orders)))
for (l, p), v in sorted(rows.items()):
    print("%5d %-7s " % (l, "incore" if p == "i" else "blocks") + "  ".join("%6.2f %.4e %.4e %.4e" % x for x in v))
print()
print("level  ideal i/b (median)   diff   worst i/b (median)         ratio  mean ratio  q999 ratio  in-core spread worst q999  ideal<=2  worst<=10%  q999<=10%")
for l in sorted({l for l, _ in rows}):
    i, b = rows[(l, "i")], rows[(l, "b")]
    ii, bi = med([x[0] for x in i]), med([x[0] for x in b])
    iw, bw = med([x[1] for x in i]), med([x[1] for x in b])
    im, bm = med([x[2] for x in i]), med([x[2] for x in b])
    iq, bq = med([x[3] for x in i]), med([x[3] for x in b])
    spread = max(x[1] for x in i) / min(x[1] for x in i)
    qspread = max(x[3] for x in i) / min(x[3] for x in i)
    print("%5d  %6.2f / %6.2f     %+5.2f  %.4e / %.4e  %5.2f  %5.2f       %5.2f       %5.2f  %5.2f                %-8s  %-10s  %s" % (
        l, ii, bi, bi - ii, iw, bw, bw / iw, bm / im, bq / iq, spread, qspread, "yes" if bi - ii >= -2 else "NO",
        "yes" if bw / iw <= 1.1 else "NO", "yes" if bq / iq <= 1.1 else "NO"))
EOF
