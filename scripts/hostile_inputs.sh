#!/usr/bin/env bash
# Hostile and broken inputs, as a tester would try them: every case must end in an error that
# names the problem (a non-zero exit, the message matched) or in a sound result, and none in a
# crash, a kill, a command run from a path or a silent nonsense result. Run by CTest.
#
#   scripts/hostile_inputs.sh [TRISTEREO [WORK_DIR]]   (default build/tristereo, a temp folder)
#
# Each case prints "ok" or "FAIL" with what happened; the exit status is the number of failures.
set -uo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
tool=$(realpath "${1:-$root/build/tristereo}")
work=${2:-$(mktemp -d)}
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
python=/usr/bin/python3
t=$root/data/samples/middlebury2001/tsukuba
L=$t/scene1.row3.col3.png M=$t/scene1.row3.col4.png R=$t/scene1.row3.col5.png
failures=0

# expect NAME PATTERN COMMAND...: an error (exit status 1 to 127: the tool's 1, the option
# parser's own codes) with PATTERN (grep -E) in the output; "ok" as the pattern: exit status 0.
# A signal (status above 128: a crash or a kill) is always a failure.
expect() {
  local name=$1 pattern=$2
  shift 2
  "$@" >out.txt 2>&1
  local rc=$?
  if [ "$pattern" = ok ] && [ $rc = 0 ]; then
    echo "ok   $name"
  elif [ "$pattern" != ok ] && [ $rc -ge 1 ] && [ $rc -le 127 ] && grep -qE -- "$pattern" out.txt; then
    echo "ok   $name: $(grep -E -- "$pattern" out.txt | head -1 | cut -c1-150)"
  else
    echo "FAIL $name (exit $rc): $(tail -2 out.txt | tr '\n' ' ' | cut -c1-300)"
    failures=$((failures + 1))
  fi
}

# --- Inputs made here: weights, images, files -------------------------------------------------
"$tool" export --format state-dict --maxdisp 32 --out sd.pt >/dev/null 2>&1
$python - <<'PY'
import io, zipfile
import numpy as np
import torch
from PIL import Image
sd = torch.load('sd.pt')
first = next(iter(sd))
nan = dict(sd)
nan[first] = sd[first].clone().fill_(float('nan'))
torch.save(nan, 'nan.pt')
torch.save({k: v.to(torch.int64) if v.is_floating_point() else v for k, v in sd.items()}, 'int.pt')
# A pickle that nests a list 100,000 deep (the reader must bound its recursion), in torch.save's
# zip layout.
deep = b'\x80\x02' + b']' * 100000 + b'a' * 99999 + b'.'
# Tuples nested 200,000 deep left on the stack below the None that STOP returns: releasing them
# crashed the tool (a recursion as deep as the nesting) until the reader emptied them one by one.
dropped = b'\x80\x02' + b'(' * 200000 + b't' * 200000 + b'N.'
for name, pickle in (('deep.pt', deep), ('dropped.pt', dropped)):
    with zipfile.ZipFile(name, 'w') as z:
        z.writestr('archive/data.pkl', pickle)
        z.writestr('archive/version', '3\n')
rng = np.random.default_rng(1)
for name, (w, h) in (('tiny', (7, 5)), ('small', (64, 48))):
    for v in 'lmr':
        Image.fromarray(rng.integers(0, 255, (h, w, 3), np.uint8)).save(f'{name}_{v}.png')
buf = io.BytesIO()
Image.open('small_l.png').save(buf, 'JPEG')
open('truncated.jpg', 'wb').write(buf.getvalue()[:len(buf.getvalue()) // 2])
PY
: >empty.png
mkdir -p folder.png
printf 'Pf\n4 2\n-1.0\n' >trailing.pfm && head -c 32 /dev/zero >>trailing.pfm && printf 'junk' >>trailing.pfm
printf 'Pf\n384 288\n-1.0\n' >zero_gt.pfm && head -c $((384 * 288 * 4)) /dev/zero >>zero_gt.pfm
echo '{"focal_px": 300, "cx": 32, "cy": 24, "baseline_lm": 0.1, "baseline_lr": 0.2, "colour": 1}' >unknown_key.json
echo '{"focal_px": 300, "cx": 1e6, "cy": 24, "baseline_lm": 0.1, "baseline_lr": 0.2}' >far_cx.json
echo '{"focal_px": 300, "cx": 32, "cy": 24, "baseline_lm": 0.1, "baseline_lr": 0.2, "width": 640, "height": 480}' >other_size.json
small=(--left small_l.png --middle small_m.png --right small_r.png)
tsukuba=(--left "$L" --middle "$M" --right "$R")
# A calibration of the 64x48 views (identity rectification, baselines 0.1 and 0.2 m), one with a
# NaN in K1 and one whose K1 is 2x2.
$python - <<'PY'
def matrix(name, rows, cols, data):
    values = ', '.join(data)
    return f'{name}: !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n   data: [ {values} ]\n'
def calibration(k1, k1_size=(3, 3)):
    k = ['300.', '0.', '32.', '0.', '300.', '24.', '0.', '0.', '1.']
    eye = ['1.', '0.', '0.', '0.', '1.', '0.', '0.', '0.', '1.']
    text = '%YAML:1.0\n---\nimage_width: 64\nimage_height: 48\n'
    for v in '123':
        text += matrix('K' + v, *k1_size, k1) if v == '1' else matrix('K' + v, 3, 3, k)
        text += matrix('D' + v, 1, 5, ['0.'] * 5)
    text += matrix('R12', 3, 3, eye) + matrix('T12', 3, 1, ['-0.1', '0.', '0.'])
    text += matrix('R13', 3, 3, eye) + matrix('T13', 3, 1, ['-0.2', '0.', '0.'])
    for v in '123':
        text += matrix('R' + v, 3, 3, eye)
    for v, tx in zip('123', ('0.', '-30.', '-60.')):
        text += matrix('P' + v, 3, 4, ['300.', '0.', '32.', tx, '0.', '300.', '24.', '0.', '0.', '0.', '1.', '0.'])
    text += matrix('Q', 4, 4, ['1.', '0.', '0.', '-32.', '0.', '1.', '0.', '-24.', '0.', '0.', '0.', '300.', '0.', '0.', '5.', '0.'])
    text += 'ratio: 2.\nviews: 10\nrms_camera1: 0.1\nrms_camera2: 0.1\nrms_camera3: 0.1\n'
    return text + 'rms_stereo_12: 0.1\nrms_stereo_13: 0.1\n'
k = ['300.', '0.', '32.', '0.', '300.', '24.', '0.', '0.', '1.']
open('calib.yaml', 'w').write(calibration(k))
open('calib_nan.yaml', 'w').write(calibration(['.Nan'] + k[1:]))
open('calib_2x2.yaml', 'w').write(calibration(['300.', '0.', '0.', '300.'], (2, 2)))
PY
# Training data whose ground truth is all NaN, and recipes with a number out of range.
"$tool" synth --no-preview --out nan_gt --count 2 --height 64 --width 128 --seed 3 >/dev/null 2>&1
$python - <<'PY'
import glob
import json
import numpy as np
for p in glob.glob('nan_gt/Disparity/*.pfm'):
    head = open(p, 'rb').read().split(b'\n', 3)[:3]
    w, h = map(int, head[1].split())
    open(p, 'wb').write(b'\n'.join(head) + b'\n' + np.full((h, w), np.nan, '<f4').tobytes())
stage = {'name': 'nan', 'kind': 'supervised', 'epochs': 1, 'lr': 0.001, 'crop': [64, 128],
         'batch': 1, 'max_steps_per_epoch': 2,
         'dataset': {'kind': 'carla', 'root': 'nan_gt', 'list': 'nan_gt/train.txt'}}
recipe = {'output': 'nan_run', 'variant': 'pre_hg_ga', 'maxdisp': 64, 'seed': 1,
          'checkpoint_every': 5, 'log_every': 1, 'stages': [stage]}
json.dump(recipe, open('nan_gt.json', 'w'))
json.dump(dict(recipe, stages=[dict(stage, lr=1e300)]), open('huge_lr.json', 'w'))
json.dump(dict(recipe, checkpoint_every=0), open('no_checkpoints.json', 'w'))
PY

# --- No shell: paths are paths ------------------------------------------------------------------
expect "a path with \$(...) and quotes is a path" ok \
  "$tool" infer --method tri-sgm --maxdisp 32 "${small[@]}" --out "it's \$(touch pwned)"
[ -e pwned ] && { echo "FAIL a command ran from a path"; failures=$((failures + 1)); }

# --- Weights ------------------------------------------------------------------------------------
expect "NaN weights" "nan.pt: '.*' holds NaN or infinite" "$tool" infer --method net --weights nan.pt "${small[@]}" --out o
expect "int64 weights" "int.pt: '.*' holds Long values" "$tool" infer --method net --weights int.pt "${small[@]}" --out o
expect "a pickle nested 100,000 deep" "deep.pt: malformed pickle \\(nested more than 1000" "$tool" infer --method net --weights deep.pt "${small[@]}" --out o
expect "a deep structure left below the result" "dropped.pt" "$tool" infer --method net --weights dropped.pt "${small[@]}" --out o
expect "missing weights" "missing.pt" "$tool" infer --method net --weights missing.pt "${small[@]}" --out o

# --- Images -------------------------------------------------------------------------------------
expect "a truncated JPEG" "truncated.jpg" "$tool" infer --method tri-sgm --maxdisp 32 --left truncated.jpg --right small_r.png --out o
expect "an empty image file" "empty.png" "$tool" infer --left empty.png --right small_r.png --out o
expect "a folder as an image" "folder.png.*folder" "$tool" infer --left folder.png --right small_r.png --out o
expect "/dev/null as an image" "/dev/null" "$tool" infer --left /dev/null --right small_r.png --out o
expect "views of different sizes" "differ in size" "$tool" infer --left small_l.png --right "$R" --out o
expect "7x5 views for the network" "below the network's smallest" "$tool" infer --method net --left tiny_l.png --middle tiny_m.png --right tiny_r.png --out o
expect "7x5 views for tri-sgm" "7 px wide" "$tool" infer --method tri-sgm --left tiny_l.png --right tiny_r.png --out o

# --- Numbers ------------------------------------------------------------------------------------
expect "--ratio 1e9" "--ratio: must be between" "$tool" infer --ratio 1e9 "${small[@]}" --out o
expect "--min-confidence nan" "--min-confidence" "$tool" infer --min-confidence nan "${small[@]}" --out o
expect "--color-max -5" "--color-max" "$tool" infer --color-max -5 "${small[@]}" --out o
expect "--max-depth -1" "--max-depth" "$tool" infer --max-depth -1 "${small[@]}" --out o
expect "--threads 1000" "--threads: must be between 1 and 256" "$tool" --threads 1000 infer "${small[@]}" --out o
expect "--maxdisp 100000" "--maxdisp" "$tool" infer --maxdisp 100000 "${small[@]}" --out o
expect "sgbm searching beyond the width" "searches 48 px of disparity, but the images are 7 px wide" \
  "$tool" infer --method sgbm --maxdisp 48 --left tiny_l.png --right tiny_r.png --out o
expect "train --max-steps -5" "--max-steps" "$tool" train --config "$root/configs/smoke.json" --max-steps -5
expect "eval --samples 0" "--samples" "$tool" eval --dataset middlebury --root "$t/.." --samples 0

# --- Memory -------------------------------------------------------------------------------------
expect "more memory than --max-memory" "needs about .* GB at its peak" "$tool" infer --max-memory 100 "${tsukuba[@]}" --out o

# --- Rig and ground truth -----------------------------------------------------------------------
expect "a rig key nobody reads" "colour" "$tool" infer --rig unknown_key.json "${small[@]}" --out o
expect "a principal point outside the image" "cx" "$tool" infer --rig far_cx.json "${small[@]}" --out o
expect "a rig of another image size" "640" "$tool" infer --rig other_size.json "${small[@]}" --out o
expect "a PFM with trailing bytes" "trailing.pfm" "$tool" infer --method tri-sgm --maxdisp 32 "${small[@]}" --gt trailing.pfm --out o
expect "ground truth without a valid pixel" "zero_gt.pfm: no ground-truth pixel" \
  "$tool" infer --method tri-sgm --maxdisp 64 "${tsukuba[@]}" --gt zero_gt.pfm --out o

# --- Calibration and training data -------------------------------------------------------------
expect "a calibration" ok "$tool" infer --method tri-sgm --maxdisp 32 --calib calib.yaml "${small[@]}" --out o_calib
expect "a NaN in calib.yaml's K1" "calib_nan.yaml:[0-9]*: 'K1' holds NaN" "$tool" infer --calib calib_nan.yaml "${small[@]}" --out o
expect "calib.yaml's K1 of the wrong size" "calib_2x2.yaml:[0-9]*: 'K1' is 2x2, expected 3x3" "$tool" rectify --calib calib_2x2.yaml "${small[@]}" --out o
expect "training on all-NaN ground truth" "stage 'nan': no ground-truth pixel" "$tool" --threads 1 train --config nan_gt.json
expect "a recipe's lr 1e300" "huge_lr.json.*lr" "$tool" train --config huge_lr.json
expect "checkpoint_every 0" "no_checkpoints.json.*checkpoint_every" "$tool" train --config no_checkpoints.json

# --- Outputs ------------------------------------------------------------------------------------
expect "every output turned off" "every output is turned off" "$tool" infer --no-pfm --no-png --no-color "${small[@]}" --out o
mkdir -p again && touch again/points.ply again/depth.pfm
expect "a run into an earlier run's folder" ok "$tool" infer --method tri-sgm --maxdisp 32 "${small[@]}" --out again
[ -e again/points.ply ] && { echo "FAIL the earlier run's points.ply is still there"; failures=$((failures + 1)); }
("$tool" infer --method tri-sgm --maxdisp 32 "${small[@]}" --out shared >shared1.txt 2>&1) &
("$tool" infer --method tri-sgm --maxdisp 32 "${small[@]}" --out shared >shared2.txt 2>&1) &
if wait %1 && wait %2; then
  echo "ok   two runs into one folder at once"
else
  echo "FAIL two runs into one folder at once: $(cat shared1.txt shared2.txt | tail -2)"
  failures=$((failures + 1))
fi

# --- What is not ours to replace --------------------------------------------------------------
# unchanged NAME PATH: PATH is still what it was before the case (its type and, for a file, its
# bytes).
mkdir -p frames/left frames/right
cp small_l.png frames/left/a.png && cp small_r.png frames/right/a.png
: >frames/left/.a.png.swp && echo notes >frames/left/notes.txt && echo x >frames/left/.DS_Store
mkfifo fifo.json && mkdir -p folder.json
made_device=0
mknod null.json c 1 3 2>/dev/null && made_device=1
stamp() { stat -c '%F %s %Y' "$1"; md5sum <"$1" 2>/dev/null | cut -c1-32; }
unchanged() {
  if [ "$(stamp "$2")" = "$3" ]; then echo "ok   $1: $2 unchanged"; else
    echo "FAIL $1: $2 was changed"; failures=$((failures + 1)); fi
}
expect "frames beside dotfiles and notes" ok "$tool" infer --method tri-sgm --maxdisp 32 --frames frames --out o_frames
before=$(stat -c '%F' fifo.json)
expect "--json a FIFO" "fifo.json: exists and is a FIFO" "$tool" infer --method tri-sgm --maxdisp 32 --frames frames --out o_frames --json fifo.json
[ "$(stat -c '%F' fifo.json)" = "$before" ] || { echo "FAIL fifo.json was replaced"; failures=$((failures + 1)); }
expect "--json a folder" "folder.json: exists and is a folder" "$tool" infer --method tri-sgm --maxdisp 32 --frames frames --out o_frames --json folder.json
if [ $made_device = 1 ]; then
  expect "--json a character device" "null.json: exists and is a character device" "$tool" infer --method tri-sgm --maxdisp 32 --frames frames --out o_frames --json null.json
  [ -c null.json ] || { echo "FAIL null.json is no longer a device"; failures=$((failures + 1)); }
fi
expect "export --out a FIFO" "fifo.json: exists and is a FIFO" "$tool" export --format state-dict --maxdisp 32 --out fifo.json
was=$(stamp frames/left/a.png)
expect "--json onto an input frame" "frames/left/a.png: is one of this run's inputs" "$tool" infer --method tri-sgm --maxdisp 32 --frames frames --out o_frames --json frames/left/a.png
unchanged "--json onto an input frame" frames/left/a.png "$was"
ln -sf frames/left/a.png link_to_input.png
expect "--json through a link to an input" "link_to_input.png: is one of this run's inputs \\(through a link" "$tool" infer --method tri-sgm --maxdisp 32 --frames frames --out o_frames --json link_to_input.png
mkdir -p out_over && cp small_l.png out_over/disparity.png && was=$(stamp out_over/disparity.png)
expect "an output named as the left view" "out_over/disparity.png: is one of this run's inputs" "$tool" infer --method tri-sgm --maxdisp 32 --left out_over/disparity.png --right small_r.png --out out_over
unchanged "an output named as the left view" out_over/disparity.png "$was"
: >a_file
expect "--stdin --out a file, before any request" "a_file: cannot create the output folder" "$tool" infer --stdin --out a_file </dev/null
expect "--json for one sample" "--json reports a stream's frame rate" "$tool" infer "${small[@]}" --out o --json o.json
: >not_a.bag
if "$tool" infer --bag not_a.bag --topics /a /b --out o 2>&1 | grep -q "built without ROS"; then
  echo "skip bags: this tristereo was built without ROS 1"
else
  $python - <<'PY'
import rosbag, rospy
from sensor_msgs.msg import Image
from PIL import Image as PilImage
import numpy as np
with rosbag.Bag('drive.bag', 'w') as bag:
    for k in range(2):
        for topic, name in (('/l', 'small_l.png'), ('/m', 'small_m.png'), ('/r', 'small_r.png')):
            pixels = np.asarray(PilImage.open(name).convert('RGB'))
            m = Image(height=pixels.shape[0], width=pixels.shape[1], encoding='rgb8', step=pixels.shape[1] * 3, data=pixels.tobytes())
            m.header.stamp = rospy.Time(10 + k)
            bag.write(topic, m, m.header.stamp)
PY
  echo '{"focal_px": 300, "cx": 32, "cy": 24, "baseline_lm": 0.1, "baseline_lr": 0.2}' >rig64.json
  was=$(stamp drive.bag)
  expect "--bag's output onto the bag" "drive.bag: is one of this run's inputs" "$tool" infer --method tri-sgm --maxdisp 32 --bag drive.bag --topics /l /m /r --rig rig64.json --out drive.bag
  ln -sf drive.bag drive_link.bag
  expect "--bag's output through a link to the bag" "drive_link.bag: is one of this run's inputs" "$tool" infer --method tri-sgm --maxdisp 32 --bag drive.bag --topics /l /m /r --rig rig64.json --out drive_link.bag
  unchanged "--bag's output onto the bag" drive.bag "$was"
  expect "--topics /l /l /r" "the topic /l is given twice" "$tool" infer --bag drive.bag --topics /l /l /r --rig rig64.json --out o_bag
  expect "a bag into a bag" ok "$tool" infer --method tri-sgm --maxdisp 32 --bag drive.bag --topics /l /m /r --rig rig64.json --out out.bag
fi

# --- Sizes within every library's limits ---------------------------------------------------------
$python - <<'PY'
import numpy as np
from PIL import Image
rng = np.random.default_rng(2)
for w in (32767, 32768):
    for v in 'lmr':
        Image.fromarray(rng.integers(0, 255, (7, w), np.uint8)).save(f'wide{w}_{v}.png')
PY
wide() { echo --left "wide$1_l.png" --middle "wide$1_m.png" --right "wide$1_r.png"; }
expect "7x32767 views, tri-sgm (at OpenCV's 16-bit limit)" ok "$tool" infer --method tri-sgm $(wide 32767) --out o_wide
expect "7x32768 views, tri-sgm" "32768x7 pixels; each side must lie in \\[1, 32767\\]" "$tool" infer --method tri-sgm $(wide 32768) --out o
expect "7x32768 views, sgbm" "each side must lie in \\[1, 32767\\]" "$tool" infer --method sgbm $(wide 32768) --out o
expect "7x32768 views, the network" "each side must lie in \\[1, 32767\\]" "$tool" infer --method net $(wide 32768) --out o

# --- Python as strict as the command line ---------------------------------------------------------
pymodule=$(dirname "$tool")/python
if [ -d "$pymodule" ]; then
  pycase() {  # NAME PATTERN CODE: CODE run by Debian's python with the module
    expect "$1" "$2" env PYTHONPATH="$pymodule" $python -c "import numpy as np, resource, tristereo; $3"
  }
  pycase "Matcher threads=10**6" "threads: must be between 1 and 256" "tristereo.Matcher('tri-sgm', 128, threads=10**6)"
  pycase "Matcher('net')" "expected sgbm or tri-sgm \\(the network is tristereo.Predictor\\)" "tristereo.Matcher('net')"
  pycase "a 30000^2 view under a 4 GB address limit" "Matcher.match on 30000x30000 needs about" \
    "resource.setrlimit(resource.RLIMIT_AS, (4 << 30, 4 << 30)); z = np.zeros((30000, 30000), np.uint8); tristereo.Matcher('tri-sgm', 128).match(z, z, z)"
  pycase "a NaN in a rig dict" "rig: 'focal_px' is nan" \
    "z = np.zeros((48, 64), np.uint8); tristereo.Matcher('tri-sgm', 32).match(z, z, z, rig=dict(focal_px=float('nan'), cx=1, cy=1, baseline_lm=0.1, baseline_lr=0.2))"
fi

# --- A server outlives bad requests ---------------------------------------------------------------
printf '%s %s %s\n' small_l.png small_m.png small_r.png >requests.txt
printf 'caf\xe9.png small_r.png\n' >>requests.txt
printf 'small_l.png\0.png small_r.png\n' >>requests.txt
printf '{"left": "small_l.png", "right": "small_r.png", "id": "x"}\n{"left": "small_l.png", "right": "small_r.png", "id": "x"}\n' >>requests.txt
printf '%s %s\n' small_l.png small_r.png >>requests.txt
"$tool" infer --method tri-sgm --maxdisp 32 --stdin --out o_served <requests.txt >replies.txt 2>served.log
replies=$($python -c "import json, sys; print(sum(1 for l in open('replies.txt', encoding='utf-8') if 'line' in json.loads(l)))" 2>&1)
if [ "$replies" = 6 ] && grep -q "byte 0xE9" replies.txt && grep -q "a NUL byte at column 12" replies.txt &&
  grep -q 'id \\"x\\" was served already' replies.txt && grep -q "3 of 6 requests failed" served.log; then
  echo "ok   --stdin: bytes not UTF-8, a NUL and an id served twice answered with errors, the rest served"
else
  echo "FAIL --stdin bad requests: $replies replies; $(tail -c 600 replies.txt; tail -2 served.log)"
  failures=$((failures + 1))
fi

# --- Calibrations and rigs of nonsense ------------------------------------------------------------
$python - <<'PY'
text = open('calib.yaml').read()
open('calib_focal_huge.yaml', 'w').write(text.replace('data: [ 300., 0., 32., 0., 300., 24.', 'data: [ 1e300, 0., 32., 0., 300., 24.', 1))
open('calib_focal_zero.yaml', 'w').write(text.replace('data: [ 300., 0., 32., 0., 300., 24.', 'data: [ 0., 0., 32., 0., 300., 24.', 1))
eye = 'data: [ 1., 0., 0., 0., 1., 0., 0., 0., 1. ]'
open('calib_rotation_zero.yaml', 'w').write(text.replace(eye, 'data: [ 0., 0., 0., 0., 0., 0., 0., 0., 0. ]', 1))
open('calib_twice.yaml', 'w').write(text + 'ratio: 3.\n')
open('calib_huge_size.yaml', 'w').write(text.replace('image_width: 64', 'image_width: 2000000000'))
PY
expect "a focal length of 1e300" "calib_focal_huge.yaml: 'K1' has a focal length of 1e\\+300" "$tool" infer --calib calib_focal_huge.yaml "${small[@]}" --out o
expect "a focal length of 0" "calib_focal_zero.yaml: 'K1' has a focal length of 0" "$tool" rectify --calib calib_focal_zero.yaml "${small[@]}" --out o
expect "a rotation of zeros" "calib_rotation_zero.yaml: 'R12' is not a rotation" "$tool" infer --calib calib_rotation_zero.yaml "${small[@]}" --out o
expect "a calibration entry given twice" "calib_twice.yaml:[0-9]*: 'ratio' is given twice" "$tool" infer --calib calib_twice.yaml "${small[@]}" --out o
expect "rectify with a 2e9-pixel image size" "calib_huge_size.yaml: image_width x image_height: 2000000000x48" "$tool" rectify --calib calib_huge_size.yaml "${small[@]}" --out o
echo '{"focal_px": 300, "cx": 32, "cy": 24, "baseline_lm": 0.1, "baseline_lr": 0.2, "focal_px": 30}' >rig_twice.json
expect "a rig key given twice" "rig_twice.json: the key \"focal_px\" is given twice" "$tool" infer --rig rig_twice.json "${small[@]}" --out o

# --- Numbers and names, as a careless script writes them --------------------------------------------
expect "--maxdisp 0x10" "--maxdisp: '0x10' is not a decimal number" "$tool" infer --maxdisp 0x10 "${small[@]}" --out o
expect "synth --count 010" "--count: '010' is not a decimal number" "$tool" synth --out o_synth --count 010
expect "--min-confidence 1e-400" "--min-confidence: '1e-400' is too small to hold" "$tool" infer --min-confidence 1e-400 "${small[@]}" --out o
expect "--video /dev/zero" "/dev/zero: a character device, not a video file" "$tool" infer --video /dev/zero /dev/zero --out o

# --- Commands -----------------------------------------------------------------------------------
expect "a misspelt command" "unknown command 'infr'" "$tool" infr --left x

echo "$failures failure(s)"
exit "$failures"
