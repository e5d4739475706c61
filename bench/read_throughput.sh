#!/usr/bin/env bash
# Reader throughput against `cat FILE > /dev/null` on the same file, warm in the page cache.
# Prints one line:
#   read_throughput file=F mb=M cat_s=S cat_mb_per_s=R cat_net_s=S reader_s=S reader_mb_per_s=R ratio=X ratio_net=Y
# cat_s is the median wall time of `cat FILE > /dev/null` (process start included, as a user would
# time it); cat_net_s subtracts the median time of `cat /dev/null > /dev/null` (start-up only).
# reader_s is the median time of read_mesh() inside qlod_bench_read (no process start).
# ratio = reader MB/s / cat MB/s (ratio_net with cat_net_s).
# Usage: bench/read_throughput.sh [FILE] [qlod_bench_read binary]   (RUNS=11 by default)
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
file="${1:-$here/../../shared/models/tri/dragon_vrip.ply}"
bin="${2:-$here/../build/qlod_bench_read}"
runs="${RUNS:-11}"
[ -f "$file" ] || { echo "no such file: $file" >&2; exit 1; }
[ -x "$bin" ] || { echo "build qlod_bench_read first (expected at $bin)" >&2; exit 1; }

# Median wall seconds of running "$@" $runs times (bash's EPOCHREALTIME, microseconds).
median_of() {
    local times=() t0 t1 i
    for ((i = 0; i < runs; i++)); do
        t0=$EPOCHREALTIME
        "$@"
        t1=$EPOCHREALTIME
        times+=("$(awk -v a="$t0" -v b="$t1" 'BEGIN { printf "%.6f", b - a }')")
    done
    printf '%s\n' "${times[@]}" | sort -g | awk '{ v[NR] = $1 } END { print v[int((NR + 1) / 2)] }'
}
cat_file() { cat "$file" > /dev/null; }
cat_empty() { cat /dev/null > /dev/null; }

cat "$file" > /dev/null  # warm the page cache
cat_s=$(median_of cat_file)
start_s=$(median_of cat_empty)
line=$("$bin" "$file" "$runs")
mb=$(sed -n 's/.* mb=\([0-9.]*\).*/\1/p' <<< "$line")
reader_s=$(sed -n 's/.* median_s=\([0-9.]*\).*/\1/p' <<< "$line")
awk -v f="$file" -v mb="$mb" -v c="$cat_s" -v s="$start_s" -v r="$reader_s" 'BEGIN {
    net = c - s; if (net <= 0) net = c
    printf "read_throughput file=%s mb=%.3f cat_s=%.5f cat_mb_per_s=%.1f cat_net_s=%.5f reader_s=%.5f reader_mb_per_s=%.1f ratio=%.3f ratio_net=%.3f\n",
        f, mb, c, mb / c, net, r, mb / r, c / r, net / r }'
