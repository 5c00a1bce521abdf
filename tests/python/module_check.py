"""`import tristereo` (the pybind11 module) against the command line and known answers.

Run by CTest: module_check.py TRISTEREO_BINARY MODULE_DIR SOURCE_DIR WORK_DIR.
- Predictor.predict on a real Tsukuba crop gives `tristereo infer`'s disparity and confidence
  (fp32, the same threads), for a triple and for a pair; uint8 and float input agree; a rig
  gives depth = f * b_LR / d;
- bad input raises (wrong shape, dtype, mismatched sizes: tristereo.Error with the CLI's text);
- the GIL is released while the network runs: another Python thread keeps running, and two
  threads predict with one Predictor at once, each result the one it has alone;
- read_pfm / write_pfm round trip; metrics on maps whose answer is known by construction;
- calibrate / Calibration / Rectifier on chessboards rendered here by ideal pinholes: the
  baselines recovered, the rig of `tristereo calibrate`, the image of `tristereo rectify`;
- float pixels outside [0, 1] or not finite are refused, naming them; Ctrl-C (SIGINT) ends a
  prediction at its next stage or network layer.
"""
import os
import signal
import subprocess
import sys
import threading
import time

import numpy as np
from PIL import Image

tristereo_binary, module_dir, source, work = sys.argv[1:5]
sys.path.insert(0, module_dir)
import tristereo  # noqa: E402

failures = []


def check(ok, what):
    print(('ok   ' if ok else 'FAIL ') + what)
    if not ok:
        failures.append(what)


def raises(kind, text, call):
    try:
        call()
    except kind as e:
        return text in str(e)
    except Exception as e:  # noqa: BLE001 - the wrong kind is a failure, reported
        print(f'  raised {type(e).__name__}: {e}')
        return False
    return False


os.makedirs(work, exist_ok=True)
tsukuba = os.path.join(source, 'data', 'samples', 'middlebury2001', 'tsukuba')
views, paths = {}, {}
for name, col in (('left', 3), ('middle', 4), ('right', 5)):
    image = Image.open(os.path.join(tsukuba, f'scene1.row3.col{col}.png')).convert('RGB')
    image = image.crop((40, 30, 40 + 216, 30 + 152))
    paths[name] = os.path.join(work, f'{name}.png')
    image.save(paths[name])
    views[name] = np.asarray(image)  # uint8 H x W x 3


def infer(*names):
    out = os.path.join(work, 'infer_' + '_'.join(names))
    args = [tristereo_binary, '--threads', '2', 'infer', '--method', 'net', '--precision', 'fp32', '--out', out,
            '--upscale-target', '0']
    for n in names:
        args += [f'--{n}', paths[n]]
    subprocess.run(args, check=True, capture_output=True)
    return (tristereo.read_pfm(os.path.join(out, 'disparity.pfm')),
            tristereo.read_pfm(os.path.join(out, 'confidence.pfm')))


# The upscaling is off throughout: this crop's small disparities would run every prediction a
# second time at 3.5x the size (minutes in all); the C++ tests cover it.
p = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0)
check(p.maxdisp == 128 and p.variant == 'pre_hg_ga', f'bundled weights {p.weights}')

cli_disparity, cli_confidence = infer('left', 'middle', 'right')
t0 = time.time()
r = p.predict(views['left'], views['middle'], views['right'])
one_pass = time.time() - t0  # one network run, refined
check(r.disparity.dtype == np.float32 and r.disparity.shape == (152, 216), 'float32 H x W')
diff = float(np.abs(r.disparity - cli_disparity).max())
check(diff <= 1e-4, f'triple: max |diff| to tristereo infer {diff:.1e} px')
check(float(np.abs(r.confidence - cli_confidence).max()) <= 1e-4, 'triple: confidence as infer')
check(r.disparity.std() > 0.5 and r.depth is None, 'a disparity map that varies; no rig, no depth')


cli_pair, _ = infer('left', 'right')
rp = p.predict(views['left'], right=views['right'])
check(float(np.abs(rp.disparity - cli_pair).max()) <= 1e-4, 'pair: as tristereo infer')

rig = {'focal_px': 615.0, 'cx': 108.0, 'cy': 76.0, 'baseline_lm': 0.1, 'baseline_lr': 0.2}
rr = p.predict(views['left'], views['middle'], views['right'], rig=rig)
d = rr.disparity
expected = np.where(d > 0, 615.0 * 0.2 / np.maximum(d, 1e-6), 0)
check(rr.depth is not None and np.allclose(rr.depth, expected, rtol=1e-4), 'rig: depth = f b / d')

check(raises(ValueError, 'H x W x 3', lambda: p.predict(np.zeros((8, 8, 5), np.uint8),
                                                      right=np.zeros((8, 8, 5), np.uint8))),
      'five channels: ValueError')
wide = np.full((32, 32, 3), 200.0, np.float32)  # 8-bit values passed as float
check(raises(ValueError, 'divide by 255', lambda: p.predict(wide, right=wide)),
      'float pixels beyond [0, 1]: ValueError naming the span')
nan = np.full((32, 32, 3), 0.5, np.float32)
nan[3, 7, 1] = np.nan
check(raises(ValueError, 'pixel (x 7, y 3) is not a finite number',
             lambda: p.predict(nan, right=np.full((32, 32, 3), 0.5, np.float32))),
      'a NaN pixel: ValueError naming it')
check(raises(TypeError, 'uint8, uint16 or float', lambda: p.predict(
    np.zeros((32, 32), np.int32), right=np.zeros((32, 32), np.int32))), 'int32: TypeError')
check(raises(tristereo.Error, 'differ', lambda: p.predict(
    views['left'], views['middle'], views['right'][:100])), 'sizes differ: tristereo.Error')
# refine_radius=0, upscale_target=0, matcher_agreement=0, hints='none': the network's output as it
# is, as tristereo infer --refine-radius 0 --upscale-target 0 --matcher-agreement 0 --hints none
# (tri-sgm's hints, the default for a triple, quantise the views to 8-bit grey, where float views
# a rounding apart from uint8 ones can differ by a level; this crop's
# disparities would be upscaled 3.5x, which grows the float-input difference below from 4e-5 to
# 5e-4 px).
raw = tristereo.Predictor(precision='fp32', threads=2, refine_radius=0, upscale_target=0,
                          matcher_agreement=0, hints='none')
out = os.path.join(work, 'infer_raw')
subprocess.run([tristereo_binary, '--threads', '2', 'infer', '--method', 'net', '--precision', 'fp32', '--out', out,
                '--refine-radius', '0', '--upscale-target', '0', '--matcher-agreement', '0',
                '--hints', 'none']
               + [a for n in ('left', 'middle', 'right')
                                           for a in (f'--{n}', paths[n])],
               check=True, capture_output=True)
rr0 = raw.predict(views['left'], views['middle'], views['right'])
cli_raw = tristereo.read_pfm(os.path.join(out, 'disparity.pfm'))
check(float(np.abs(rr0.disparity - cli_raw).max()) <= 1e-4, 'refine_radius=0: as infer')
check(float(np.abs(rr0.disparity - r.disparity).max()) > 1e-2, 'the refinement changes it')
# tri-sgm's agreement (on by default) moves values by at most its bound, 1 px, where its trusted
# pixels do not take them whatever the network's, its holes keep the network's value and the
# network vetoes nothing.
unmatched = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0,
                               matcher_agreement=0)
ru = unmatched.predict(views['left'], views['middle'], views['right'])
untrusted = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0, matcher_trust=0,
                                matcher_holes='network', matcher_veto=0,
                                matcher_veto_model='none')
rn = untrusted.predict(views['left'], views['middle'], views['right'])
moved = np.abs(ru.disparity - rn.disparity)
check(moved.max() > 1e-2 and moved.max() <= 1 + 1e-4,
      f'matcher_agreement: moves some values, by at most 1 px ({moved.max():.3f})')
# The background holes (the default) change tri-sgm's holes alone, to the farther of their
# neighbours: the same tri-sgm (the network's range, 128, both pairs, census as the network's
# check runs it) through the Matcher marks them, and its filled output has those values.
background = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0, matcher_trust=0,
                                 matcher_veto=0, matcher_veto_model='none')
rb = background.predict(views['left'], views['middle'], views['right']).disparity
changed = np.abs(rb - rn.disparity) > 1e-6
holes = tristereo.Matcher('tri-sgm', maxdisp=128, threads=2, cost='census', fill=False).match(
    views['left'], views['middle'], views['right']).disparity == 0
filled = tristereo.Matcher('tri-sgm', maxdisp=128, threads=2, fill=True, cost='census').match(
    views['left'], views['middle'], views['right']).disparity
check(changed.any() and not (changed & ~holes).any() and
      float(np.abs(rb - filled)[holes & (filled > 0)].max()) <= 1e-6,
      f'matcher_holes=background: changes {int(changed.sum())} pixels, all in tri-sgm\'s holes, '
      'to its fill')
# The veto (on by default: the learned model on a triple) changes some of tri-sgm's kept pixels,
# the hand rule (matcher_veto_model='none') others.
vetoing = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0, matcher_trust=0)
rv = vetoing.predict(views['left'], views['middle'], views['right']).disparity
check(float(np.abs(rv - rb).max()) > 1e-2, 'matcher_veto_model: changes some pixels')
ruled = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0, matcher_trust=0,
                            matcher_veto_model='none')
rh = ruled.predict(views['left'], views['middle'], views['right']).disparity
check(float(np.abs(rh - rb).max()) > 1e-2 and float(np.abs(rh - rv).max()) > 1e-2,
      'matcher_veto: the rule changes pixels, others than the model')
check(raises(tristereo.Error, 'nowhere.json',
             lambda: tristereo.Predictor(matcher_veto_model='/nowhere.json')),
      'matcher_veto_model: a missing file is named')
# A stereo pair's pixels: the rule (the default) and, beside it, the pairs' model.
pair_ruled = vetoing.predict(views['left'], right=views['right']).disparity
pair_vetoed = tristereo.Predictor(precision='fp32', threads=2, upscale_target=0, matcher_trust=0,
                                  matcher_pair_veto_model='bundled').predict(
                                      views['left'], right=views['right']).disparity
check(float(np.abs(pair_vetoed - pair_ruled).max()) > 1e-2,
      'matcher_pair_veto_model: changes pixels of a pair')
check(raises(tristereo.Error, 'nowhere_pair.json',
             lambda: tristereo.Predictor(matcher_pair_veto_model='/nowhere_pair.json')),
      'matcher_pair_veto_model: a missing file is named')
check(raises(tristereo.Error, "matcher_holes: must be network, bounded or background, not 'fill'",
             lambda: tristereo.Predictor(matcher_holes='fill')),
      'matcher_holes: a bad rule is named')
check(raises(tristereo.Error, 'matcher_agreement: must be between 0 and 16, not -1',
             lambda: tristereo.Predictor(matcher_agreement=-1)),
      'bad matcher_agreement: tristereo.Error')
# Unrefined, since the refinement's 256 value levels can turn 1e-5 px into a level's step.
as_float = {k: v.astype(np.float32) / 255 for k, v in views.items()}
rf = raw.predict(as_float['left'], middle=as_float['middle'], right=as_float['right'])
check(float(np.abs(rf.disparity - rr0.disparity).max()) <= 1e-4, 'float [0, 1] input = uint8 input')
check(raises(tristereo.Error, 'radius', lambda: tristereo.Predictor(refine_radius=-1)),
      'bad refine_radius: tristereo.Error')
check(raises(tristereo.Error, 'min_confidence',
             lambda: tristereo.Predictor(refine_min_confidence=2)),
      'bad refine_min_confidence: tristereo.Error')
check(raises(tristereo.Error, 'upscale', lambda: tristereo.Predictor(upscale_target=1.5)),
      'bad upscale_target: tristereo.Error')
# estimate_radius=0: the soft-argmin over all levels, as tristereo infer --estimate-radius 0.
mean = tristereo.Predictor(precision='fp32', threads=2, refine_radius=0, upscale_target=0,
                           estimate_radius=0)
out0 = os.path.join(work, 'infer_mean')
subprocess.run([tristereo_binary, '--threads', '2', 'infer', '--method', 'net', '--precision', 'fp32', '--out', out0,
                '--refine-radius', '0', '--upscale-target', '0', '--estimate-radius', '0']
               + [a for n in ('left', 'middle', 'right') for a in (f'--{n}', paths[n])],
               check=True, capture_output=True)
rm = mean.predict(views['left'], views['middle'], views['right'])
check(float(np.abs(rm.disparity - tristereo.read_pfm(os.path.join(out0, 'disparity.pfm'))).max())
      <= 1e-4, 'estimate_radius=0: as infer')
check(float(np.abs(rm.disparity - rr0.disparity).max()) > 1e-2, 'the estimate near the mode differs')
check(raises(tristereo.Error, 'estimate_radius', lambda: tristereo.Predictor(estimate_radius=-1)),
      'bad estimate_radius: tristereo.Error')
# hints: an array on the left view guides the network as tristereo infer --hints FILE does.
hints = np.zeros((152, 216), np.float32)
hints[::4, ::4] = 20.0
hints_path = os.path.join(work, 'hints.pfm')
tristereo.write_pfm(hints_path, hints)
outh = os.path.join(work, 'infer_hints')
subprocess.run([tristereo_binary, '--threads', '2', 'infer', '--method', 'net', '--precision', 'fp32', '--out', outh,
                '--refine-radius', '0', '--upscale-target', '0', '--matcher-agreement', '0',
                '--hints', hints_path]
               + [a for n in ('left', 'middle', 'right') for a in (f'--{n}', paths[n])],
               check=True, capture_output=True)
rh = raw.predict(views['left'], views['middle'], views['right'], hints=hints)
check(float(np.abs(rh.disparity - tristereo.read_pfm(os.path.join(outh, 'disparity.pfm'))).max())
      <= 1e-4, 'hints array: as infer --hints FILE')
check(float(np.abs(rh.disparity - rr0.disparity).max()) > 1e-1, 'the hints change it')
check(raises(tristereo.Error, "unknown source 'lidar'", lambda: tristereo.Predictor(hints='lidar')),
      'bad hints source: tristereo.Error')
check(raises(tristereo.Error, 'differ', lambda: raw.predict(
    views['left'], views['middle'], views['right'], hints=hints[:100])), 'hints of another size')
check(raises(tristereo.Error, 'missing.pt', lambda: tristereo.Predictor(weights='missing.pt')),
      'missing weights: tristereo.Error naming the file')
check(raises(tristereo.Error, 'fp16', lambda: tristereo.Predictor(precision='fp16')),
      'bad precision: tristereo.Error')

# The GIL is released and one Predictor serves two threads at once (a triple and a pair, as
# computed one after the other above), while this thread keeps counting.
count, results = 0, {}
workers = [threading.Thread(target=lambda: results.__setitem__('triple', p.predict(
               views['left'], views['middle'], views['right']))),
           threading.Thread(target=lambda: results.__setitem__('pair', p.predict(
               views['left'], right=views['right'])))]
for w in workers:
    w.start()
time.sleep(0.05)
while any(w.is_alive() for w in workers):
    count += 1
for w in workers:
    w.join()
check(count > 10000, f'another thread ran during the predictions ({count} loop turns)')
check('triple' in results and np.array_equal(results['triple'].disparity, r.disparity) and
      np.array_equal(results['triple'].confidence, r.confidence),
      'two threads at once: the triple as predicted alone')
check('pair' in results and np.array_equal(results['pair'].disparity, rp.disparity),
      'two threads at once: the pair as predicted alone')

pfm = os.path.join(work, 'x.pfm')
m = np.arange(12, dtype=np.float32).reshape(3, 4) - 2.5
tristereo.write_pfm(pfm, m)
check(np.array_equal(tristereo.read_pfm(pfm), m), 'PFM round trip')

gt = np.full((10, 10), 20.0, np.float32)
pred = gt + 1.0
pred[:, :5] += 3.0  # half the pixels 4 px off: D1 outliers (> 3 px and > 5 %)
pred[9, 9] = 50.0  # one 30 px off: a blob of another surface
valid = np.ones_like(gt)
valid[0, :] = 0  # one row without ground truth
mt = tristereo.metrics(pred, gt, valid, maxdisp=128)
check(mt['pixels'] == 90 and abs(mt['epe'] - (45 * 4 + 44 * 1 + 30) / 90) < 1e-6 and
      abs(mt['d1'] - 100 * 46 / 90) < 1e-6 and abs(mt['px1'] - 100.0) < 1e-6 and
      abs(mt['bad2'] - 100 * 46 / 90) < 1e-6 and abs(mt['gross'] - 100 / 90) < 1e-6,
      f'metrics by construction: {mt}')



# Calibration from Python: chessboards rendered here (ideal pinholes 0.05 and 0.10 m apart),
# calibrated by the module and by `tristereo calibrate` on the same files: the same rig, the
# baselines recovered, and rectified views equal to `tristereo rectify`'s.
def render_board(centre_x, pose_r, pose_t, cols=9, rows=6, square=0.03, size=(320, 240), f=400.0,
                 centre_y=0.0):
    w, h = size
    s = 2  # supersampling
    u = (np.arange(w * s) + 0.5) / s - 0.5
    v = (np.arange(h * s) + 0.5) / s - 0.5
    uu, vv = np.meshgrid(u, v)
    rays = np.stack([(uu - w / 2) / f, (vv - h / 2) / f, np.ones_like(uu)], -1)
    o = pose_r.T @ (np.array([centre_x, centre_y, 0.0]) - pose_t)
    d = rays @ pose_r  # = (pose_r.T @ ray) for every ray
    lam = -o[2] / d[..., 2]
    bx, by = o[0] + lam * d[..., 0], o[1] + lam * d[..., 1]
    inside = (bx >= -square) & (bx < cols * square) & (by >= -square) & (by < rows * square)
    margin = ((bx >= -1.8 * square) & (bx < (cols + 0.8) * square) & (by >= -1.8 * square) &
              (by < (rows + 0.8) * square))
    parity = (np.floor(bx / square) + np.floor(by / square)).astype(np.int64) & 1
    value = np.where(inside, np.where(parity == 1, 0.95, 0.05), np.where(margin, 0.95, 0.4))
    return (255 * value.reshape(h, s, w, s).mean((1, 3))).round().astype(np.uint8)


def rotation(rx, ry, rz):
    cx, sx, cy, sy, cz, sz = np.cos(rx), np.sin(rx), np.cos(ry), np.sin(ry), np.cos(rz), np.sin(rz)
    return (np.array([[cz, -sz, 0], [sz, cz, 0], [0, 0, 1]]) @
            np.array([[cy, 0, sy], [0, 1, 0], [-sy, 0, cy]]) @
            np.array([[1, 0, 0], [0, cx, -sx], [0, sx, cx]]))


rng = np.random.default_rng(4)
calib_views = {'left': [], 'middle': [], 'right': []}
os.makedirs(os.path.join(work, 'calib'), exist_ok=True)
for i in range(8):
    r = rotation(*rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.15, 0.15))
    middle_of_board = np.array([0.12, 0.075, 0.0])
    t = np.array([rng.uniform(0.03, 0.07), rng.uniform(-0.02, 0.02), rng.uniform(0.65, 0.8)])
    t = t - r @ middle_of_board
    for name, x in (('left', 0.0), ('middle', 0.05), ('right', 0.10)):
        image = render_board(x, r, t)
        calib_views[name].append(image)
        Image.fromarray(image).save(os.path.join(work, 'calib', f'{name}_{i}.png'))
calibration, report = tristereo.calibrate(calib_views['left'], calib_views['middle'],
                                          calib_views['right'], board=(9, 6), square=0.03)
rig_py = calibration.rig
check(len(report['used']) == 8 and abs(rig_py['baseline_lm'] - 0.05) < 0.0005 and
      abs(rig_py['baseline_lr'] - 0.10) < 0.001 and abs(calibration.ratio - 2) < 0.01,
      f'calibrate: {len(report["used"])} views, baselines {rig_py["baseline_lm"]:.5f} / '
      f'{rig_py["baseline_lr"]:.5f} m, ratio {calibration.ratio:.4f}')
pattern = lambda n: os.path.join(work, 'calib', f'{n}_*.png')  # noqa: E731
yaml = os.path.join(work, 'cli_calib.yaml')
subprocess.run([tristereo_binary, 'calibrate', '--left', pattern('left'), '--middle',
                pattern('middle'), '--right', pattern('right'), '--board', '9x6', '--square',
                '0.03', '--out', yaml], check=True, capture_output=True)
cli = tristereo.Calibration.read(yaml)
check(abs(cli.ratio - calibration.ratio) < 1e-9 and
      abs(cli.rig['baseline_lr'] - rig_py['baseline_lr']) < 1e-9,
      'calibrate: the same rig as tristereo calibrate')
rectifier = tristereo.Rectifier(calibration)
rectified = rectifier.rectify(calib_views['right'][0], 2)
subprocess.run([tristereo_binary, 'rectify', '--calib', yaml, '--left', pattern('left')[:-5] + '0.png',
                '--middle', pattern('middle')[:-5] + '0.png', '--right',
                pattern('right')[:-5] + '0.png', '--out', os.path.join(work, 'rect')], check=True,
               capture_output=True)
cli_rectified = np.asarray(Image.open(os.path.join(work, 'rect', 'right.png')).convert('L'))
check(rectified.dtype == np.uint8 and rectified.shape == (240, 320) and
      np.array_equal(rectified, cli_rectified),
      'Rectifier.rectify: tristereo rectify\'s image')
check(raises(tristereo.Error, 'matched by order', lambda: tristereo.calibrate(
    calib_views['left'], calib_views['middle'], calib_views['right'][:-1], square=0.03)),
      'calibrate: unmatched counts raise with the reason')
# An L-shaped rig: Top 5 cm above Left (the same boards seen from there), Right 10 cm right.
rng = np.random.default_rng(4)
tops = []
for i in range(8):
    r = rotation(*rng.uniform(-0.3, 0.3, 2), rng.uniform(-0.15, 0.15))
    t = np.array([rng.uniform(0.03, 0.07), rng.uniform(-0.02, 0.02), rng.uniform(0.65, 0.8)])
    tops.append(render_board(0.0, r, t - r @ np.array([0.12, 0.075, 0.0]), centre_y=-0.05))
l_shaped, l_report = tristereo.calibrate(calib_views['left'], right=calib_views['right'],
                                         top=tops, board=(9, 6), square=0.03)
check(l_shaped.layout == 'l-shaped' and abs(l_shaped.rig['baseline_lt'] - 0.05) < 0.0005 and
      abs(l_shaped.ratio - 2) < 0.01 and l_report['column_p95_px'] < 0.3,
      f'calibrate(top=...): {l_shaped.layout}, b_LT {l_shaped.rig["baseline_lt"]:.5f} m, ratio '
      f'{l_shaped.ratio:.4f}, columns p95 {l_report["column_p95_px"]:.3f} px')
check(calibration.layout == 'inline' and raises(tristereo.Error, 'one of them', lambda: tristereo.calibrate(
    calib_views['left'], calib_views['middle'], calib_views['right'], top=tops, square=0.03)),
      'calibrate: middle and top together raise')

# The classical matchers: what tristereo infer --method writes, for a triple (tri-sgm, with its
# confidence) and a pair (sgbm, none), and their errors.
def infer_classical(method, names, *extra):
    out = os.path.join(work, f'infer_{method}_' + '_'.join(names))
    args = [tristereo_binary, '--threads', '2', 'infer', '--method', method, '--maxdisp', '48',
            '--out', out, *extra]
    for n in names:
        args += [f'--{n}', paths[n]]
    subprocess.run(args, check=True, capture_output=True)
    return out


tri = tristereo.Matcher('tri-sgm', maxdisp=48)
rt = tri.match(views['left'], views['middle'], views['right'])
out_tri = infer_classical('tri-sgm', ('left', 'middle', 'right'))
check(np.array_equal(rt.disparity, tristereo.read_pfm(os.path.join(out_tri, 'disparity.pfm'))) and
      np.array_equal(rt.confidence, tristereo.read_pfm(os.path.join(out_tri, 'confidence.pfm'))),
      'Matcher tri-sgm: infer --method tri-sgm\'s disparity and confidence')
check(rt.disparity.std() > 0.5 and rt.depth is None, 'Matcher: a map that varies; no rig, no depth')
learned = tristereo.Matcher('tri-sgm', maxdisp=48, cost='learned').match(
    views['left'], views['middle'], views['right'])
out_learned = infer_classical('tri-sgm', ('left', 'middle', 'right'), '--cost', 'learned')
census = tristereo.Matcher('tri-sgm', maxdisp=48, cost='census').match(
    views['left'], views['middle'], views['right'])
check(np.array_equal(learned.disparity,
                     tristereo.read_pfm(os.path.join(out_learned, 'disparity.pfm'))) and
      np.array_equal(learned.disparity, rt.disparity) and
      not np.array_equal(learned.disparity, census.disparity),
      'Matcher tri-sgm cost=learned: infer --cost learned\'s disparity, the default, not '
      'census\'s')
# Any number of views: the in-line triple as views is the triple; a vertical view whose image
# is the triple's transposed gives the transposed map; bad views are named.
mv = tri.match_views(views['left'], [(views['right'], 'horizontal', 1.0),
                                     (views['middle'], 'horizontal', 0.5)])
check(np.array_equal(mv.disparity, rt.disparity) and np.array_equal(mv.confidence, rt.confidence),
      'Matcher.match_views on (R 1, M 1/2): match\'s disparity and confidence')
t = lambda a: np.ascontiguousarray(np.transpose(a, (1, 0, 2)))
unfilled = tristereo.Matcher("tri-sgm", maxdisp=48, fill=False)  # fill works along rows
rh = unfilled.match(views['left'], views['middle'], views['right'])
mt = unfilled.match_views(t(views['left']), [(t(views['right']), 'vertical', 1.0),
                                        (t(views['middle']), 'vertical', 0.5)])
check(np.array_equal(mt.disparity.T, rh.disparity) and (rh.disparity == 0).any(),
      'Matcher.match_views: vertical views of the transposed images give the transposed map')
lt = tri.match(views['left'], right=views['right'], top=views['middle'])
lv = tri.match_views(views['left'], [(views['right'], 'horizontal', 1.0),
                                     (views['middle'], 'vertical', -0.5)])
check(np.array_equal(lt.disparity, lv.disparity) and not np.array_equal(lt.disparity, rt.disparity),
      'Matcher.match(top=...): the L-shaped rig, Top along columns at d / ratio')
check(raises(ValueError, 'give one', lambda: tri.match(
          views['left'], views['middle'], views['right'], top=views['middle'])),
      'Matcher.match: top and middle both given is refused')
check(raises(tristereo.Error, 'view 2: its share', lambda: tri.match_views(
          views['left'], [(views['right'], 'horizontal', 1.0), (views['middle'], 'vertical', 0)])),
      'Matcher.match_views: a zero share names the view')
check(raises(tristereo.Error, "axis 'up'", lambda: tri.match_views(
          views['left'], [(views['right'], 'up', 1.0)])),
      'Matcher.match_views: an unknown axis names it')
check(raises(ValueError, 'views[0]: expected (image, axis, share)',
             lambda: tri.match_views(views['left'], [views['right']])),
      'Matcher.match_views: a view that is not (image, axis, share) is named')
check(raises(tristereo.Error, "'sift'", lambda: tristereo.Matcher(cost='sift')),
      'Matcher: an unknown cost names it')
sg = tristereo.Matcher('sgbm', maxdisp=48, sgbm_pair='wide')
rs = sg.match(views['left'], right=views['right'], rig=rig)
out_sg = infer_classical('sgbm', ('left', 'right'), '--sgbm-pair', 'wide')
check(np.array_equal(rs.disparity, tristereo.read_pfm(os.path.join(out_sg, 'disparity.pfm'))) and
      rs.confidence is None and rs.depth is not None,
      'Matcher sgbm on a pair: infer --method sgbm\'s disparity, no confidence, a depth')
check(raises(ValueError, "'census': expected sgbm or tri-sgm", lambda: tristereo.Matcher('census')),
      'Matcher: an unknown method names it and offers only what the Matcher takes')
methods = tristereo.methods()
check([m['name'] for m in methods] == ['net', 'sgbm', 'tri-sgm'] and
      [m['name'] for m in methods if m['classical']] == ['sgbm', 'tri-sgm'] and
      [m['has_confidence'] for m in methods] == [True, False, True],
      'methods(): the registry, as infer --method takes it')
check(raises(ValueError, 'tristereo.Predictor', lambda: tristereo.Matcher('net')),
      'Matcher: the network is the Predictor')
# As strict as the command line: threads bounded as --threads is, the memory estimate and the
# size limits before any pixel is converted, a rig's NaN named.
for threads in (0, 257, 10**6):
    check(raises(tristereo.Error, 'threads: must be between 1 and 256',
                 lambda: tristereo.Matcher('tri-sgm', threads=threads)),
          f'Matcher threads={threads}: refused in the command line\'s bounds')
    check(raises(tristereo.Error, 'threads: must be between 1 and 256',
                 lambda: tristereo.Predictor(threads=threads)),
          f'Predictor threads={threads}: refused in the command line\'s bounds')
blank = np.zeros((4000, 4000), np.uint8)
started = time.time()
check(raises(tristereo.Error, 'Matcher.match on 4000x4000 needs about',
             lambda: tristereo.Matcher('tri-sgm', max_memory_mb=500).match(blank, blank, blank)) and
      time.time() - started < 0.5,
      'Matcher: a call over its memory budget is refused before its views are converted')
budgeted = tristereo.Predictor(precision='fp32', threads=2, max_memory_mb=500)
check(raises(tristereo.Error, 'Predictor.predict on 4000x4000 needs about',
             lambda: budgeted.predict(blank, blank, blank)),
      'Predictor: a call over its memory budget is refused before its views are converted')
wide = np.zeros((7, 32768), np.uint8)
check(raises(ValueError, 'each side must lie in [1, 32767]', lambda: tri.match(wide, wide, wide)),
      'Matcher: a side past OpenCV\'s 16-bit coordinates is refused, naming the limit')
check(raises(ValueError, "rig: 'focal_px' is nan", lambda: tri.match(
    views['left'], views['middle'], views['right'], rig=dict(rig, focal_px=float('nan')))),
      'Matcher: a NaN in a rig dict is named')
check(raises(tristereo.Error, 'views', lambda: tristereo.Matcher(views='all')),
      'Matcher: bad views name the setting')

# The Matcher's keywords are infer's options of the same names (one table binds both, and the
# node's parameters): every one listed by infer --help, each default taken back, a bad value
# refused with infer's text, an unknown keyword a TypeError that names it.
settings = tristereo.matcher_options()
names = [o['name'] for o in settings]
infer_help = subprocess.run([tristereo_binary, 'infer', '--help'], capture_output=True,
                            text=True).stdout
flags = ['--' + n.replace('_', '-') for n in names]
check(len(names) >= 18 and 'census_weight' in names and 'sgbm_pair' in names and
      all(f + ' ' in infer_help or f + ',' in infer_help for f in flags),
      f'matcher_options(): {len(names)} settings, each an option of infer --help')
check(all(tristereo.Matcher('tri-sgm', **{o['name']: o['default']}) is not None for o in settings),
      'Matcher: every setting takes its default, given as text')
typed = tristereo.Matcher('tri-sgm', maxdisp=32, fill=False, census_weight=0.25, tri_sgm_p1=20,
                          cost='census')
check(typed.method == 'tri-sgm', 'Matcher: bools, floats and ints are taken as such')


def same_refusal(name, value, says, construct):
    """infer --name-with-dashes VALUE and construct(name=VALUE) refuse it with one text."""
    flag = '--' + name.replace('_', '-')
    cli = subprocess.run([tristereo_binary, 'infer', '--left', 'x.png', '--right', 'y.png',
                          '--out', os.path.join(work, 'never'), flag, str(value)],
                         capture_output=True, text=True)
    check(cli.returncode != 0 and f'{flag}: {says}' in cli.stderr and
          raises(tristereo.Error, f'{name}: {says}', lambda: construct(**{name: value})),
          f'{construct.__name__} and infer refuse a bad value with the same text: ' +
          cli.stderr.strip()[:80])


same_refusal('census_weight', 20, 'must be between 0 and 16, not 20', tristereo.Matcher)
# The Predictor's keywords likewise (their own table: infer/predictor_options.h).
predictor_settings = tristereo.predictor_options()
predictor_names = [o['name'] for o in predictor_settings]
check(len(predictor_names) >= 14 and 'matcher_veto_model' in predictor_names and
      all('--' + n.replace('_', '-') + ' ' in infer_help for n in predictor_names),
      f'predictor_options(): {len(predictor_names)} settings, each an option of infer --help')
check(not set(predictor_names) & set(names), 'the two tables share no name')
same_refusal('refine_sigma', 0, 'must be between 0.1 and 1000, not 0', tristereo.Predictor)
check(raises(TypeError, 'Predictor: keyword refine: unknown (the settings are confidence_radius',
             lambda: tristereo.Predictor(refine=3)),
      'Predictor: an unknown keyword is a TypeError that lists the settings')
check(raises(TypeError, 'keyword colour: unknown (the settings are views, fill',
             lambda: tristereo.Matcher(colour='red')),
      'Matcher: an unknown keyword is a TypeError that lists the settings')
check(raises(TypeError, 'fill: expected a bool, a number or a str, not list',
             lambda: tristereo.Matcher(fill=[1])),
      'Matcher: a value of no setting\'s type is a TypeError naming the keyword')

# Ctrl-C ends a prediction at its next stage or network layer, not when it is done: with the
# default upscaling this crop's prediction runs the network on views upscaled about 4x (ten times
# the one-pass prediction above), and a SIGINT early in it ends it within a layer.
q = tristereo.Predictor(precision='fp32', threads=2)
timer = threading.Timer(0.05, lambda: os.kill(os.getpid(), signal.SIGINT))
timer.start()
t0 = time.time()
try:
    q.predict(views['left'], views['middle'], views['right'])
    interrupted = False
except KeyboardInterrupt:
    interrupted = True
took = time.time() - t0
timer.join()
check(interrupted and took < 2 * one_pass,
      f'Ctrl-C: KeyboardInterrupt after {took:.2f} s (a one-pass prediction: {one_pass:.2f} s)')

if failures:
    sys.exit(f'{len(failures)} failed')
