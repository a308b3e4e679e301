#!/usr/bin/env bash
# Writes the seed corpus of the query_request fuzz target (tests/fuzz/corpus/query_request/):
# textile.v1.SearchRequest messages encoded by protoc from text format, naming the fuzzer's
# catalogue (tests/fuzz/query_request_fuzzer.cc: ids t000_r0 ... t002_r1, classes c000..c002).
# Uploads use a 32 x 32, 3-light capture from textile-synth and tests/fuzz/corpus/sample_image/.
#   BUILD_DIR=build tests/fuzz/query_request_seeds.sh
set -euo pipefail
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
BIN=${BUILD_DIR:-$ROOT/build}/bin
OUT=$ROOT/tests/fuzz/corpus/query_request
TMP=$(mktemp -d)
trap 'rm -rf "$TMP"' EXIT
mkdir -p "$OUT"
"$BIN/textile-synth" --out "$TMP/synth" --size 32 --classes 1 --rotations 0 --lights 3 --seed 3 --quiet
CAPTURE=$(dirname "$(find "$TMP/synth" -name light_directions.txt | head -1)")

octal() { python3 -c 'import sys; print("".join("\\%03o" % b for b in open(sys.argv[1], "rb").read()))' "$1"; }
seed() {  # NAME TEXT: one SearchRequest in text format
  protoc -I "$ROOT/proto" --encode=textile.v1.SearchRequest textile/v1/query.proto <<< "$2" > "$OUT/$1.bin"
}

seed stored_default 'sample_id: "t000_r0"'
seed stored_single 'sample_id: "t001_r1" method: "gabor" data: "albedo" k: 3 filter { class_name: "c001" } exclude_self: true'
seed stored_unknown 'sample_id: "t999_r9" k: 2'
seed fusion_text 'sample_id: "t002_r0" fusion: "gabor/albedo,ring/albedo~centred:2,histogram/albedo~sqrt:0.5" mode: APPROXIMATE'
seed weights 'sample_id: "t000_r1" weights { method: "schmid" data: "normal" transform: "centred" weight: 0.5 } weights { method: "mr8" data: "albedo" } mode: BRUTE_FORCE filter { id_prefix: "t00" } k: 100'
seed bad_names 'sample_id: "t000_r0" method: "gobor" data: "albedo"'
seed k_too_large 'sample_id: "t000_r0" k: 5000'
seed vectors_wrong_size 'vectors { vectors { method: "mr4" data: "gradient" values: [1, 2, 3] } } query_id: "v"'
# mr4/gradient has 4 values (4 filters x 1 channel), in the layout the store holds
seed vectors 'vectors { vectors { method: "mr4" data: "gradient" values: [0.5, 0.25, 0.125, 1] } } method: "mr4" data: "gradient" query_id: "v" exclude_self: true'
seed image_png "image: \"$(octal "$CAPTURE/$(sed -n 1p "$CAPTURE/filenames.txt")")\" k: 4"
seed image_tiff "image: \"$(octal "$ROOT/tests/fuzz/corpus/sample_image/rgb8.tif")\" method: \"wedge\" data: \"albedo\""
# a 2 x 2 TIFF whose header says 30000 x 30000 (a 164-byte upload that would decode to 2.7 GB)
python3 - "$ROOT/tests/fuzz/corpus/sample_image/rgb8.tif" "$TMP/bomb.tif" <<'EOF'
import struct, sys
b = bytearray(open(sys.argv[1], "rb").read())
struct.pack_into("<H", b, 18, 30000); struct.pack_into("<H", b, 30, 30000)
open(sys.argv[2], "wb").write(b)
EOF
seed image_declares_gigapixels "image: \"$(octal "$TMP/bomb.tif")\""
# 164 bytes declaring 30000 x 30000 RGB of 146 bits per sample (tests/fuzz/image_bombs.py)
seed image_tiff_146_bits "image: \"$(octal "$ROOT/tests/fuzz/corpus/sample_image/bits146.tif")\" query_id: \"q\""
# a capture whose second image (2 x 2) differs in size from the first (4 x 4)
grey=$(octal "$ROOT/tests/fuzz/corpus/sample_image/grey8.png")
rgb=$(octal "$ROOT/tests/fuzz/corpus/sample_image/rgb16.png")
seed capture_sizes_differ "capture { images: \"$grey\" images: \"$rgb\" images: \"$grey\" lights { z: 1 } lights { x: 0.5 z: 1 } lights { y: 0.5 z: 1 } }"
capture="capture {"
i=1
while read -r name; do
  capture+=" images: \"$(octal "$CAPTURE/$name")\""
  read -r x y z < <(sed -n "${i}p" "$CAPTURE/light_directions.txt")
  capture+=" lights { x: $x y: $y z: $z }"
  i=$((i + 1))
done < "$CAPTURE/filenames.txt"
[[ -f $CAPTURE/mask.png ]] && capture+=" mask: \"$(octal "$CAPTURE/mask.png")\""
seed capture "$capture ps_method: \"ls\" integrator: \"dct\" } query_id: \"upload\" k: 3"
seed capture_one_image "capture { images: \"$(octal "$CAPTURE/$(sed -n 1p "$CAPTURE/filenames.txt")")\" lights { z: 1 } } k: 3"
ls -l "$OUT"
