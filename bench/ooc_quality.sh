#!/usr/bin/env bash
# SPDX-License-Identifier: MIT
# Block (out-of-core) quality against in core on the same input (issue 6: % ideal within 2 points and
# Hausdorff within 10 % per level). qlod_bench_ooc (bench_ooc.cpp) runs the two chains, with the same
# simplify settings and no smoothing (the out-of-core path does not smooth):
#   blocks  stream_ingest + block_simplify at --memory M (blocks sized from the budget, or --block-quads Q),
#           the same code as `qlod build --memory M` (its levels written straight from the store)
#   incore  build_store + simplify() in memory
# then `compare` measures every level of both against the input: % ideal (valence-4 interior vertices)
# and the symmetric Hausdorff distance relative to the input's bounding-box diagonal (hausdorff.h,
# SAMPLES face samples per direction). Two cases by default:
#   dragon_split1  /tmp/qlod-bench/dragon_split1.ply (2.6M quads), --memory 32M (blocks from the budget),
#                  4 levels (as qlod build makes them)
#   blub           quad/blub_quadrangulated.obj as PLY, --memory 16.2M --block-quads 1184 (six blocks of a
#                  sixth of the model: forced into blocks; the 1/4 level fits and the rest runs in core), 3 levels
# Usage: nice -n 10 bench/ooc_quality.sh [BUILD_DIR]   (default: build beside this script)
# Environment: ONLY (dragon_split1 and/or blub), SAMPLES (1000000), QLOD_BENCH_DIR (/tmp/qlod-bench),
# GLOBAL (1: the global poly-chord rounds before each block pass, global_polychord.h; 0: blocks alone),
# BLOCK_ARGS (more options for the blocks run, e.g. "--passes-per-level 3 --area-shares 0 --global-frame 0
# --carry-quadrics 1": bench_ooc.cpp).
# Prints per level: quads, % ideal (blocks, in core, difference), Hausdorff (blocks, in core, ratio), and
# whether the issue's two criteria hold.
set -euo pipefail
here=$(cd "$(dirname "$0")/.." && pwd)
build=${1:-$here/build}
dir=${QLOD_BENCH_DIR:-/tmp/qlod-bench}
models=${QLOD_MODELS:-$here/../shared/models}
samples=${SAMPLES:-1000000}
bench=$build/qlod_bench_ooc
[ -x "$bench" ] || { echo "ooc_quality.sh: $bench not built" >&2; exit 1; }
out=$dir/quality
mkdir -p "$out"

run_case() {  # NAME INPUT LEVELS BLOCK-ARGS...
  local name=$1 in=$2 levels=$3
  shift 3
  rm -f "$out/${name}"_*_lod*.ply
  "$bench" blocks "$in" "$out/${name}_blocks" --levels "$levels" --scratch "$out" --global-polychords "${GLOBAL:-1}" "$@" ${BLOCK_ARGS:-} \
    > "$out/$name.blocks.txt"
  "$bench" incore "$in" "$out/${name}_incore" --levels "$levels" > "$out/$name.incore.txt"
  "$bench" compare "$in" "$out/${name}_blocks" "$out/${name}_incore" --levels "$levels" --samples "$samples" \
    > "$out/$name.compare.txt"
  echo "== $name ($*): $(grep -E '^blocks:' "$out/$name.blocks.txt" | head -1)"
  grep -E '^(pass|blocks|incore)' "$out/$name.blocks.txt" "$out/$name.incore.txt" | sed 's/^/   /'
  python3 - "$out/$name.compare.txt" <<'EOF'
import re, sys
rows = {}
for line in open(sys.argv[1]):
    m = re.match(r"level (\d+) (\S+): (\d+) quads, ([\d.]+) % ideal, Hausdorff \S+ \(rel ([\d.e-]+)\)", line)
    if m:
        k, who = int(m.group(1)), "blocks" if m.group(2).endswith("_blocks") else "incore"
        rows.setdefault(k, {})[who] = (int(m.group(3)), float(m.group(4)), float(m.group(5)))
print("   level  quads(b/i)        ideal_b  ideal_i   diff  haus_b    haus_i    ratio  ideal<=2  haus<=10%")
for k in sorted(rows):
    b, i = rows[k]["blocks"], rows[k]["incore"]
    d = b[1] - i[1]
    r = b[2] / i[2] if i[2] > 0 else float("inf")
    print("   %5d  %8d/%-8d  %7.2f  %7.2f  %+5.2f  %.6f  %.6f  %5.2f  %-8s  %s" % (
        k, b[0], i[0], b[1], i[1], d, b[2], i[2], r, "yes" if d >= -2 else "NO", "yes" if r <= 1.1 else "NO"))
EOF
}

for n in ${ONLY:-dragon_split1 blub}; do
  case $n in
    dragon_split1) run_case dragon_split1 "$dir/dragon_split1.ply" 4 --memory 32M ;;
    blub)
      ply=$out/blub.ply
      [ -f "$ply" ] || "$build/qlod" build "$models/quad/blub_quadrangulated.obj" -o "$ply" --levels 0 2> /dev/null
      run_case blub "$ply" 3 --memory 16.2M --block-quads 1184 ;;
    *) echo "ooc_quality.sh: unknown case $n" >&2; exit 1 ;;
  esac
done
