#!/bin/sh
# SPDX-License-Identifier: MIT
# Makes the large inputs of the QMS benchmarks OUTSIDE the repository, in $QLOD_BENCH_DIR (default
# /tmp/qlod-bench): one Catmull-Clark split (on-surface points) of the shared tri/dragon_vrip.ply,
# 2,614,242 quads, as binary PLY; with --second also the second split (about 10.5 million quads); with
# --third the second and a third split too (dragon_split3.ply, about 41.8 million quads, 1.2 GB: the
# out-of-core scale curve's 4e7 point: 41,827,872 quads; 5 min, 2.3 GB of RSS).
# Files that already exist are kept. Usage:
#   bench/make_inputs.sh [--second | --third] [BUILD_DIR]  (BUILD_DIR default: build-bench beside this script)
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)
second=0
third=0
if [ "${1:-}" = "--second" ]; then second=1; shift; fi
if [ "${1:-}" = "--third" ]; then second=1; third=1; shift; fi
build=${1:-$here/build-bench}
models=${QLOD_MODELS:-$here/../shared/models}
dir=${QLOD_BENCH_DIR:-/tmp/qlod-bench}
bin=$build/qlod_bench_qms
[ -x "$bin" ] || { echo "make_inputs.sh: $bin not built (cmake --build $build --target qlod_bench_qms)" >&2; exit 1; }
[ -f "$models/tri/dragon_vrip.ply" ] || { echo "make_inputs.sh: $models/tri/dragon_vrip.ply missing" >&2; exit 1; }
mkdir -p "$dir"
if [ ! -f "$dir/dragon_split1.ply" ]; then
  "$bin" --split "$models/tri/dragon_vrip.ply" "$dir/dragon_split1.ply" --times 1
fi
if [ "$second" = 1 ] && [ ! -f "$dir/dragon_split2.ply" ]; then
  "$bin" --split "$dir/dragon_split1.ply" "$dir/dragon_split2.ply" --times 1
fi
if [ "$third" = 1 ] && [ ! -f "$dir/dragon_split3.ply" ]; then
  "$bin" --split "$dir/dragon_split2.ply" "$dir/dragon_split3.ply" --times 1
fi
ls -l "$dir"
