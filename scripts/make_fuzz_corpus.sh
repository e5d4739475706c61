#!/bin/bash
# Writes the seed corpora of the fuzz targets (fuzz/): small valid files of every format and feature
# the readers know, generated here (never copied from the shared models), one folder per target:
#   scripts/make_fuzz_corpus.sh OUTDIR   ->  OUTDIR/fuzz_obj/, fuzz_ply/, fuzz_off/, fuzz_gltf/, fuzz_simplify/
# Binary files are spelled out byte by byte (little-endian unless the format says otherwise).
set -eu
OUT=${1:?usage: make_fuzz_corpus.sh OUTDIR}
mkdir -p "$OUT"/fuzz_obj "$OUT"/fuzz_ply "$OUT"/fuzz_off "$OUT"/fuzz_gltf "$OUT"/fuzz_simplify

# Byte helpers: u8/u16/u32 little-endian, be32 big-endian, f32 takes the IEEE bits in hex.
byte() { printf "\\x$(printf %02x $(($1 & 255)))"; }
u8() { byte "$1"; }
u16() { byte "$1"; byte $(($1 >> 8)); }
u32() { byte "$1"; byte $(($1 >> 8)); byte $(($1 >> 16)); byte $(($1 >> 24)); }
be32() { byte $(($1 >> 24)); byte $(($1 >> 16)); byte $(($1 >> 8)); byte "$1"; }
f32() { u32 "$((16#$1))"; }
bef32() { be32 "$((16#$1))"; }
ZERO=00000000 ONE=3f800000 HALF=3f000000

# ---- OBJ ----
D=$OUT/fuzz_obj
printf 'v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n' > "$D/triangle.obj"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nvn 0 0 1\nf 1/1/1 2/2/1 3/3/1 4/4/1\n' > "$D/quad_vt_vn.obj"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf -4 -3 -2 -1\n' > "$D/negative.obj"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1//1 2//1 3//1\nf 1/1 3/1 4/1\n' > "$D/forms.obj"
printf 'mtllib m.mtl\no thing\ng a b\ns 1\nv 0 0 0 1\nv 1 0 0 0.5 0.5 0.5\nv 1 1 0\nv 0 1 0\nusemtl red\nf 1 2 3 4\nusemtl blue\nl 1 2 3\np 1\n' > "$D/statements.obj"
printf '# comment\r\nv 0 0 0\r\nv 1 0 0\r\nv 0 1 0\r\nfo 1 2 3 # tail\r\n' > "$D/crlf.obj"
printf 'v 1e-3 -2.5E+2 .5\nv 1 0 0\nv 0 1 0\nv 0 0 1\nvt 0.5\nf 1/1 2/1 3/1\nf 1/1 3/1 4/1\nf 1/1 4/1 2/1\nf 2/1 4/1 3/1\n' > "$D/tetra.obj"
{
  for z in 0 1; do for y in 0 1; do for x in 0 1; do echo "v $x $y $z"; done; done; done
  echo "f 1 3 4 2"; echo "f 5 6 8 7"; echo "f 1 2 6 5"; echo "f 3 7 8 4"; echo "f 1 5 7 3"; echo "f 2 4 8 6"
} > "$D/cube.obj"
printf 'v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0.5 1.5 0\nf 1 2 3 5 4\n' > "$D/pentagon.obj"

# ---- PLY ----
D=$OUT/fuzz_ply
H='property float x\nproperty float y\nproperty float z\n'
printf "ply\nformat ascii 1.0\ncomment quad\nelement vertex 4\n${H}element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n" > "$D/ascii_quad.ply"
printf "ply\nformat ascii 1.0\nelement vertex 3\n${H}property float nx\nproperty float ny\nproperty float nz\nproperty float s\nproperty float t\nproperty uchar red\nelement face 1\nproperty list uchar uint vertex_index\nelement edge 1\nproperty int vertex1\nproperty int vertex2\nend_header\n0 0 0 0 0 1 0 0 255\n1 0 0 0 0 1 1 0 0\n0 1 0 0 0 1 0 1 7\n3 0 1 2\n0 1\n" > "$D/ascii_attrs.ply"
{
  printf "ply\nformat binary_little_endian 1.0\nelement vertex 4\n${H}property float u\nproperty float v\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
  f32 $ZERO; f32 $ZERO; f32 $ZERO; f32 $ZERO; f32 $ZERO
  f32 $ONE; f32 $ZERO; f32 $ZERO; f32 $ONE; f32 $ZERO
  f32 $ONE; f32 $ONE; f32 $ZERO; f32 $ONE; f32 $ONE
  f32 $ZERO; f32 $ONE; f32 $ZERO; f32 $ZERO; f32 $ONE
  u8 4; u32 0; u32 1; u32 2; u32 3
} > "$D/binary_le_uv.ply"
{
  printf "ply\nformat binary_big_endian 1.0\nelement vertex 3\nproperty double x\nproperty double y\nproperty double z\nelement face 1\nproperty list uchar ushort vertex_indices\nproperty list uchar float texcoord\nend_header\n"
  for v in "0 0 0" "1 0 0" "0 1 0"; do for c in $v; do
    if [ "$c" = 1 ]; then be32 $((16#3ff00000)); be32 0; else be32 0; be32 0; fi
  done; done
  u8 3; u8 0; u8 0; u8 0; u8 1; u8 0; u8 2
  u8 6; bef32 $ZERO; bef32 $ZERO; bef32 $ONE; bef32 $ZERO; bef32 $ZERO; bef32 $ONE
} > "$D/binary_be_texcoord.ply"
{
  printf "ply\nformat binary_little_endian 1.0\nelement material 1\nproperty uchar a\nelement vertex 3\nproperty short x\nproperty int y\nproperty uint z\nproperty int8 q\nelement face 1\nproperty list int int32 vertex_indices\nend_header\n"
  u8 9
  u16 0; u32 0; u32 0; u8 1
  u16 1; u32 0; u32 0; u8 2
  u16 0; u32 1; u32 0; u8 3
  u32 3; u32 0; u32 1; u32 2
} > "$D/binary_types.ply"

# ---- OFF ----
D=$OUT/fuzz_off
printf 'OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n' > "$D/quad.off"
printf '# comment\nOFF\n# counts\n3 1 3\n0 0 0 # v0\n1 0 0\n0 1 0\n3 0 1 2 1 0 0\n' > "$D/comments.off"
printf 'COFF 3 1 0\n0 0 0 255 0 0 255\n1 0 0 0 255 0 255\n0 1 0 0 0 255 255\n3 0 1 2\n' > "$D/coff_one_line.off"
printf 'NOFF\n3 1 0\n0 0 0 0 0 1\n1 0 0 0 0 1\n0 1 0 0 0 1\n3 0 1 2\n' > "$D/noff.off"
printf 'STOFF\n3 1 0\n0 0 0 0 0\n1 0 0 1 0\n0 1 0 0 1\n3 2 1 0\n' > "$D/stoff.off"
printf '3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n' > "$D/no_keyword.off"
{
  printf 'OFF BINARY\n'
  be32 4; be32 1; be32 0
  for v in "$ZERO $ZERO $ZERO" "$ONE $ZERO $ZERO" "$ONE $ONE $ZERO" "$ZERO $ONE $ZERO"; do for c in $v; do bef32 "$c"; done; done
  be32 4; be32 0; be32 1; be32 2; be32 3; be32 1; bef32 $HALF
} > "$D/binary.off"

# ---- glTF / GLB ----
D=$OUT/fuzz_gltf
# One quad: 4 float3 positions (48 bytes) then 6 ushort indices (12 bytes), 60 bytes.
quad_bin() {
  for v in "$ZERO $ZERO $ZERO" "$ONE $ZERO $ZERO" "$ONE $ONE $ZERO" "$ZERO $ONE $ZERO"; do for c in $v; do f32 "$c"; done; done
  for i in 0 1 2 0 2 3; do u16 $i; done
}
ACC='"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[0,0,0],"max":[1,1,0]},{"bufferView":1,"componentType":5123,"count":6,"type":"SCALAR"}]'
VIEWS='"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":12}]'
B64=$(quad_bin | base64 -w0)
gltf_doc() {  # $1: extra top-level members, $2: primitive extras, $3: buffer, $4: node extras
  printf '{"asset":{"version":"2.0"},%s"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0%s}],"meshes":[{"primitives":[{"attributes":{"POSITION":0},"indices":1%s}]}],%s,%s,"buffers":[%s]}' \
    "$1" "$4" "$2" "$ACC" "$VIEWS" "$3"
}
gltf_doc '' '' "{\"byteLength\":60,\"uri\":\"data:application/octet-stream;base64,$B64\"}" '' > "$D/data_uri.gltf"
gltf_doc '"extensionsUsed":["FB_ngon_encoding"],' ',"mode":4,"material":0' \
  "{\"byteLength\":60,\"uri\":\"data:application/gltf-buffer;base64,$B64\"}" ',"translation":[1,2,3],"scale":[1,1,-1]' \
  | sed 's/"buffers"/"materials":[{"name":"red"}],"buffers"/' > "$D/ngon_material.gltf"
gltf_doc '' ',"mode":5' "{\"byteLength\":60,\"uri\":\"data:application/octet-stream;base64,$B64\"}" \
  ',"matrix":[1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1]' > "$D/strip_matrix.gltf"
gltf_doc '' ',"mode":6' '{"byteLength":60,"uri":"b.bin"}' '' > "$D/fan_external.gltf"
# GLB: header, JSON chunk padded with spaces, BIN chunk padded with zeros.
glb() {  # $1: JSON text, $2: a command printing the BIN bytes
  local json=$1 pad bin binlen
  while [ $(( ${#json} % 4 )) -ne 0 ]; do json="$json "; done
  bin=$(mktemp); $2 > "$bin"; binlen=$(stat -c %s "$bin")
  pad=$(( (4 - binlen % 4) % 4 )); binlen=$((binlen + pad))
  printf 'glTF'; u32 2; u32 $((12 + 8 + ${#json} + 8 + binlen))
  u32 ${#json}; printf 'JSON'; printf '%s' "$json"
  u32 $binlen; printf 'BIN\0'; cat "$bin"; head -c $pad /dev/zero
  rm -f "$bin"
}
glb "$(gltf_doc '' '' '{"byteLength":60}' '')" quad_bin > "$D/quad.glb"
glb "$(gltf_doc '"extensionsUsed":["FB_ngon_encoding"],' '' '{"byteLength":60}' ',"rotation":[0,0,0.7071068,0.7071068]')" quad_bin > "$D/ngon_rotated.glb"

# ---- simplifier: [shape/flags] [n] [m] [settings...] [jitter and drop bits...] (fuzz_simplify.cpp) ----
D=$OUT/fuzz_simplify
for seed in 0 1 2 3 4 5 6 7 8 9 10 11; do
  LC_ALL=C awk -v seed=$seed 'BEGIN {
    x = seed * 7919 + 17
    n = 40 + (seed * 37) % 300
    printf "%c%c%c", (seed % 3) + 4 * (seed % 4), 3 + seed, 3 + (seed * 5) % 9
    for (i = 0; i < n; ++i) { x = (x * 1103515245 + 12345) % 2147483648; printf "%c", int(x / 65536) % 256 }
  }' > "$D/seed_$seed.bin"
done
printf '\x00\x08\x08\x00\x40\x02\x06\x06\xf2\x00' > "$D/grid_defaults.bin"
printf '\x02\x06\x06\x01\x20\x10\x08\x06\x06\xf2\x00' > "$D/torus_targets.bin"
echo "seed corpora written to $OUT"
