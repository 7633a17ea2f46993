#!/bin/sh
# Large, odd and hostile inputs through `bodyfit fit`: exit code, wall time and peak RSS per case
# (README "Large and odd inputs"). Writes its inputs and outputs under ${1:-/tmp/bodyfit_odd}.
#   tools/bench/odd_inputs.sh [WORK_DIR] [big|limits|all]   (needs build/app/bodyfit, python3, GNU time)
# "big": the large valid inputs (slow: tens of seconds each); "limits": the issue-18 cases
# (each should end within seconds); default all.
set -u
ROOT=$(cd "$(dirname "$0")/../.." && pwd)
B="$ROOT/build/app/bodyfit"
S="$ROOT/../shared/data/samples/openpose"
I="$ROOT/assets/samples/000000000785.jpg"
K="$ROOT/assets/samples/000000000785_keypoints.json"
W=${1:-/tmp/bodyfit_odd}
WHAT=${2:-all}
mkdir -p "$W" && cd "$W" || exit 1

# Inputs: a grey 6000 x 4000 PNG and a 1 x 1 PNG (written with zlib only), one person scaled
# from the pexels sample, 50 people on a grid, all confidences zero, all points in one pixel;
# for the limits: a PNG header declaring 100000 x 100000, a real 12500 x 12000 PNG (150 MP),
# a 200 MB keypoint file, a COCO file with 10,000 annotations of one image, intrinsics files.
python3 - "$S" "$K" "$WHAT" <<'PYEOF'
import json, os, struct, sys, zlib
S, K, WHAT = sys.argv[1], sys.argv[2], sys.argv[3]
def chunk(t, d): return struct.pack('>I', len(d)) + t + d + struct.pack('>I', zlib.crc32(t + d) & 0xffffffff)
def png(path, w, h, declared_only=False):
    f = open(path, 'wb')
    f.write(b'\x89PNG\r\n\x1a\n' + chunk(b'IHDR', struct.pack('>IIBBBBB', w, h, 8, 2, 0, 0, 0)))
    if declared_only:
        f.write(chunk(b'IDAT', b'junk') + chunk(b'IEND', b'')); return
    c = zlib.compressobj(1); row = b'\x00' + b'\x80\x80\x80' * w; data = b''
    for y in range(h):
        data += c.compress(row)
        if len(data) > 1 << 20: f.write(chunk(b'IDAT', data)); data = b''
    f.write(chunk(b'IDAT', data + c.flush()) + chunk(b'IEND', b''))
dump = lambda name, people: json.dump({'version': 1.3, 'people': people}, open(name, 'w'))
if WHAT in ('all', 'big'):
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
    dump('one_keypoints.json', [person(3000, 2000, 0.6)])
    dump('fifty_keypoints.json', [person(3000 + (i % 10 - 4.5) * 550, 2000 + (i // 10 - 2) * 750, 0.22) for i in range(50)])
    z = person(3000, 2000, 0.6); z['pose_keypoints_2d'][2::3] = [0.0] * 25
    dump('zero_keypoints.json', [z])
    dump('tiny_keypoints.json', [{'pose_keypoints_2d': [0.5, 0.5, 0.9] * 25}])
if WHAT in ('all', 'limits'):
    png('declared_100000x100000.png', 100000, 100000, declared_only=True)
    if not os.path.exists('real_150mp.png'): png('real_150mp.png', 12500, 12000)
    sample = json.load(open(K))['people'][0]
    if not os.path.exists('huge_200mb_keypoints.json'):
        n = 200 * 1024 * 1024 // len(json.dumps(sample)) + 1
        dump('huge_200mb_keypoints.json', [sample] * n)
    xy = sample['pose_keypoints_2d']
    coco17 = [0, 16, 15, 18, 17, 5, 2, 6, 3, 7, 4, 12, 9, 13, 10, 14, 11]  # BODY_25 index of each COCO point
    kp = []
    for b in coco17: kp += [xy[3 * b], xy[3 * b + 1], 2 if xy[3 * b + 2] > 0 else 0]
    json.dump({'images': [{'id': 1, 'file_name': '000000000785.jpg', 'width': 640, 'height': 425}],
               'annotations': [{'id': i, 'image_id': 1, 'keypoints': kp, 'num_keypoints': 17} for i in range(10000)],
               'categories': [{'id': 1, 'name': 'person'}]}, open('coco_10000.json', 'w'))
    json.dump({'fx': 500, 'cx': 1e12, 'cy': 240}, open('k_far_principal.json', 'w'))
    json.dump({'K': [[1.2, 0, 0.5], [0, 1.2, 0.5], [0, 0, 1]]}, open('k_normalised.json', 'w'))
    json.dump({'global_orient': [3.14159, 0, 0], 'body_pose': [0] * 69, 'betas': [0], 'transl': [0, 0, -4]},
              open('init_behind.json', 'w'))
    for d in ('d1', 'd2'):
        os.makedirs(d, exist_ok=True); json.dump(json.load(open(K)), open(d + '/x_keypoints.json', 'w'))
    open('same_stem.txt', 'w').write('- d1/x_keypoints.json\n- d2/x_keypoints.json\n')
    open('one_item.txt', 'w').write(os.path.abspath(os.path.dirname(K)) + '/000000000785.jpg ' + K + '\n')
    json.dump({'people': []}, open('empty_keypoints.json', 'w'))
    open('nobody.txt', 'w').write('- empty_keypoints.json\n')
PYEOF

# run NAME [--pre SHELL_PREFIX] ARGS...: `bodyfit fit ARGS --out out_NAME` under GNU time.
run() {
  name=$1; shift
  pre=""
  if [ "$1" = "--pre" ]; then pre=$2; shift 2; fi
  rm -rf "out_$name"
  sh -c "$pre exec /usr/bin/time -v \"\$0\" \"\$@\"" "$B" fit "$@" --out "out_$name" > "log_$name.txt" 2>&1
  rc=$?
  wall=$(grep "Elapsed (wall" "log_$name.txt" | awk '{print $NF}')
  rss=$(grep "Maximum resident" "log_$name.txt" | awk '{print $NF}')
  msg=$(grep -m1 "^bodyfit: \(error\|warning\)" "log_$name.txt" | cut -c1-150)
  echo "$name: exit $rc, wall $wall, peak RSS $((${rss:-0} / 1024)) MB, $(ls "out_$name" 2>/dev/null | wc -l) files; $msg"
}
if [ "$WHAT" = all ] || [ "$WHAT" = big ]; then
  run pexels_4016x6016 --image "$S/pexels-anete-lusina-4793258.jpg" --keypoints "$S/pexels-anete-lusina-4793258_keypoints.json"
  run big_6000x4000 --image big_6000x4000.png --keypoints one_keypoints.json
  run fifty_people --image big_6000x4000.png --keypoints fifty_keypoints.json
  run fifty_people_json_only --image big_6000x4000.png --keypoints fifty_keypoints.json \
    --no-overlay --no-side-view --no-debug-image --no-gltf
  run zero_confidence --image big_6000x4000.png --keypoints zero_keypoints.json
  run one_pixel_image --image one_px.png --keypoints tiny_keypoints.json
fi
if [ "$WHAT" = all ] || [ "$WHAT" = limits ]; then
  run jobs_100000 --list one_item.txt --jobs 100000
  run jobs_1000_vmem_3gb --pre "ulimit -v 3000000;" --list one_item.txt --jobs 1000
  run declared_100000x100000_png --image declared_100000x100000.png --keypoints "$K"
  run real_150mp_png --image real_150mp.png --keypoints "$K"
  run image_size_100000x100000 --image-size 100000x100000 --keypoints "$K"
  run principal_point_1e12 --image "$I" --keypoints "$K" --principal-point 1e12,240
  run principal_point_5000 --image "$I" --keypoints "$K" --principal-point 5000,240
  run focal_1e-6 --image "$I" --keypoints "$K" --focal 1e-6
  run intrinsics_cx_1e12 --image "$I" --keypoints "$K" --intrinsics k_far_principal.json
  run intrinsics_normalised_k --image "$I" --keypoints "$K" --intrinsics k_normalised.json
  run focal_-500 --image "$I" --keypoints "$K" --focal -500
  run focal_nan --image "$I" --keypoints "$K" --focal nan
  run fov_0 --image "$I" --keypoints "$K" --fov 0
  run max_people_-3 --image "$I" --keypoints "$K" --max-people -3
  run person_-1 --image "$I" --keypoints "$K" --person -1
  run keypoints_200mb --image "$I" --keypoints huge_200mb_keypoints.json --max-people 1
  run keypoints_200mb_all --image "$I" --keypoints huge_200mb_keypoints.json
  run coco_10000_annotations --image "$I" --keypoints coco_10000.json
  run coco_10000_item_timeout_5 --image "$I" --keypoints coco_10000.json --item-timeout 5
  run init_behind_camera --image "$I" --keypoints "$K" --init init_behind.json
  run principal_point_nan --image "$I" --keypoints "$K" --principal-point nan,nan
  run full_disk_64k --pre "trap '' XFSZ; ulimit -f 64;" --image "$I" --keypoints "$K"
  run same_stem_list --list same_stem.txt --image-size 640x480
  run min_confidence_2 --image "$I" --keypoints "$K" --min-confidence 2
  run shard_2_of_2 --list one_item.txt --shard 2/2
  run list_is_a_folder --list d1
  run resume_nobody_first --list nobody.txt --image-size 640x480
  cp -r out_resume_nobody_first out_keep && run resume_nobody_again --pre "rm -rf out_resume_nobody_again; cp -r out_keep out_resume_nobody_again;" --list nobody.txt --image-size 640x480; rm -rf out_keep
  printf 'unknown_subcommand: '; "$B" fitt --help > /dev/null 2>&1; echo "exit $?"
  printf 'ceres log lines on stderr (init behind the camera): '; grep -c "trust_region\|minimizer.cc" log_init_behind_camera.txt
fi
