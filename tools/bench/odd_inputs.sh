#!/bin/sh
# Large and odd inputs through `bodyfit fit`: exit code, wall time and peak RSS per case (README
# "Large and odd inputs"). Writes its inputs and outputs under ${1:-/tmp/bodyfit_odd}.
#   tools/bench/odd_inputs.sh [WORK_DIR]        (needs build/app/bodyfit, python3, GNU time)
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
B="$ROOT/build/app/bodyfit"
S="$ROOT/../shared/data/samples/openpose"
W=${1:-/tmp/bodyfit_odd}
mkdir -p "$W" && cd "$W" || exit 1

# Inputs: a grey 6000 x 4000 PNG and a 1 x 1 PNG (written with zlib only), one person scaled
# from the pexels sample, 50 people on a grid, all confidences zero, all points in one pixel.
python3 - "$S" <<'EOF'
import json, struct, sys, zlib
S = sys.argv[1]
def png(path, w, h):
    row = b'\x00' + b'\x80\x80\x80' * w
    raw = zlib.compress(row * h, 1)
    def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
    open(path, 'wb').write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0))
                           + chunk(b'IDAT', raw) + chunk(b'IEND', b''))
png('big_6000x4000.png', 6000, 4000)
png('one_px.png', 1, 1)
p = json.load(open(S + '/pexels-anete-lusina-4793258_keypoints.json'))['people'][0]['pose_keypoints_2d']
vis = [k for k in range(25) if p[3 * k + 2] > 0]
cx = sum(p[3 * k] for k in vis) / len(vis); cy = sum(p[3 * k + 1] for k in vis) / len(vis)
def person(x0, y0, s):
    q = list(p)
    for k in vis:
        q[3 * k] = x0 + (p[3 * k] - cx) * s; q[3 * k + 1] = y0 + (p[3 * k + 1] - cy) * s
    return {'pose_keypoints_2d': q}
dump = lambda name, people: json.dump({'version': 1.3, 'people': people}, open(name, 'w'))
dump('one_keypoints.json', [person(3000, 2000, 0.6)])
dump('fifty_keypoints.json', [person(3000 + (i % 10 - 4.5) * 550, 2000 + (i // 10 - 2) * 750, 0.22) for i in range(50)])
z = person(3000, 2000, 0.6); z['pose_keypoints_2d'][2::3] = [0.0] * 25
dump('zero_keypoints.json', [z])
dump('tiny_keypoints.json', [{'pose_keypoints_2d': [0.5, 0.5, 0.9] * 25}])
EOF

run() {
  name=$1; shift
  rm -rf "out_$name"
  /usr/bin/time -v "$B" fit "$@" --out "out_$name" > "log_$name.txt" 2>&1
  rc=$?
  wall=$(grep "Elapsed (wall" "log_$name.txt" | awk '{print $NF}')
  rss=$(grep "Maximum resident" "log_$name.txt" | awk '{print $NF}')
  echo "$name: exit $rc, wall $wall, peak RSS $((rss / 1024)) MB, $(ls "out_$name" 2>/dev/null | wc -l) files"
}
run pexels_4016x6016 --image "$S/pexels-anete-lusina-4793258.jpg" --keypoints "$S/pexels-anete-lusina-4793258_keypoints.json"
run big_6000x4000 --image big_6000x4000.png --keypoints one_keypoints.json
run fifty_people --image big_6000x4000.png --keypoints fifty_keypoints.json
run fifty_people_json_only --image big_6000x4000.png --keypoints fifty_keypoints.json \
  --no-overlay --no-side-view --no-debug-image --no-gltf
run zero_confidence --image big_6000x4000.png --keypoints zero_keypoints.json
run one_pixel_image --image one_px.png --keypoints tiny_keypoints.json
