#!/usr/bin/python3
"""The candidates the learned veto trains on (scripts/train_veto.py): each training and
validation set's network map (the default pipeline without its agreement step) and tri-sgm's map
as the agreement step runs it (census, range 128), unfilled and filled, with their confidences,
by `tristereo infer`; and the readers the veto's training and the studies under research/ share.

  veto_candidates.py DIR   writes DIR/<mode>/<set>/{net,sgm,fill}/ (about 15 minutes on 2 cores;
                           a set already done is skipped, so an interrupted dump resumes)

Environment: TRISTEREO (the binary, default build/tristereo), DATA (../shared/data), WEIGHTS and
PAIR_WEIGHTS (the network's; default the bundled ones), PRECISION (the network's, fp32), HINTS
(the network's, `infer --hints`; default auto), SETS, MODES and TRIPLES (space-separated: which
sets, e.g. one k-fold trunk's held-out fold; which of tri and pair; which of the supervised view
triples 135 123 531 543, as the trainer's middlebury_views has them, the mirrored 531 and 543
flipped to read left to right; default all sets and modes, 135 alone; a triple with xF after it,
e.g. 135x0.5, has its views and ground truth resized by F in (0, 1]). A triple other than 135 is
the set `Set@triple` to `load`. Needs /usr/bin/python3 with numpy and PIL, and the built
`tristereo` module (build/python).
"""
import os
import subprocess
import sys

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, 'build', 'python'))
import tristereo  # noqa: E402

DATA = os.environ.get('DATA', os.path.join(ROOT, '..', 'shared', 'data'))
TRAIN = ('middlebury2005/Books middlebury2005/Laundry middlebury2005/Moebius '
         'middlebury2005/Reindeer middlebury2006/Baby2 middlebury2006/Bowling2 '
         'middlebury2006/Cloth2 middlebury2006/Cloth3 middlebury2006/Cloth4 middlebury2006/Midd2 '
         'middlebury2006/Monopoly middlebury2006/Rocks2 middlebury2006/Wood2').split()
VAL = 'middlebury2005/Art middlebury2005/Dolls middlebury2006/Baby3 middlebury2006/Lampshade2'.split()
MODES = ('tri', 'pair')
MAXDISP = 128
# tri-sgm as the network's agreement step runs it (agreement_matcher_options): census, not the
# front ends' learned cost; the veto reads that matcher's pixels.
MATCHER = ['--cost', 'census', '--maxdisp', str(MAXDISP)]
# The supervised view triples (src/data/middlebury_views.h): Left, Middle, Right, the
# ground truth's view and its divisor to the triple's wide pixels (half size: 2; 1 -> 3 is half
# of 1 -> 5), and whether all are mirrored so that the Left view reads left to right.
TRIPLES = {'135': (1, 3, 5, 1, 2, False), '123': (1, 2, 3, 1, 4, False),
           '531': (5, 3, 1, 5, 2, True), '543': (5, 4, 3, 5, 4, True)}


def parse_triple(t):
    """'531' -> ('531', 1.0); '135x0.5' -> ('135', 0.5): a supervised view triple, its views
    and ground truth resized by the factor after it (a rig with smaller disparities)."""
    triple, _, scale = t.partition('x')
    try:
        factor = float(scale) if scale else 1.0
    except ValueError:
        factor = 0.0
    if triple not in TRIPLES or not 0 < factor <= 1:
        sys.exit(f'{t}: unknown triple (known: {" ".join(TRIPLES)}, each optionally with xF, '
                 f'F in (0, 1]: the views resized by F)')
    return triple, factor


def split_set(s):
    """'middlebury2005/Books@531x0.5' -> ('middlebury2005/Books', '531', 0.5); no suffix: 135
    at full size."""
    name, _, triple = s.partition('@')
    return (name,) + parse_triple(triple or '135')


def scaled_size(img, factor):
    """The size tristereo's rescale gives (rounded, at least 1 px)."""
    return tuple(max(1, round(n * factor)) for n in img.size)


def view(s, i, mirrored, factor=1.0):
    img = Image.open(f'{DATA}/{s}/view{i}.png').convert('RGB')
    img = img.transpose(Image.FLIP_LEFT_RIGHT) if mirrored else img
    return img if factor == 1 else img.resize(scaled_size(img, factor), Image.BOX)


def triple_views(out, s, triple, mode):
    """The infer arguments of a set's triple (or its Left-Right pair); mirrored views are
    written once under out/views."""
    base, factor = parse_triple(triple)
    left, middle, right, _, _, mirrored = TRIPLES[base]
    paths = {}
    for key, i in (('left', left), ('middle', middle), ('right', right)):
        paths[key] = f'{DATA}/{s}/view{i}.png'
        if mirrored or factor != 1:
            paths[key] = os.path.join(out, 'views', f'{os.path.basename(s)}@{triple}', f'{key}.png')
            if not os.path.exists(paths[key]):
                os.makedirs(os.path.dirname(paths[key]), exist_ok=True)
                view(s, i, mirrored, factor).save(paths[key])
    args = ['--left', paths['left'], '--right', paths['right']]
    return args + (['--middle', paths['middle']] if mode == 'tri' else [])


def chosen_sets():
    """The sets SETS names (default all, training and validation); exits naming an unknown one."""
    sets = os.environ['SETS'].split() if 'SETS' in os.environ else TRAIN + VAL
    unknown = [x for x in sets if x not in TRAIN + VAL]
    if unknown:
        sys.exit(f'SETS: unknown {" ".join(unknown)} (sets are {" ".join(TRAIN + VAL)})')
    return sets


def dump(out):
    tool = os.environ.get('TRISTEREO', os.path.join(ROOT, 'build', 'tristereo'))
    weights = []
    if 'WEIGHTS' in os.environ:
        weights = ['--weights', os.environ['WEIGHTS'], '--pair-weights',
                   os.environ.get('PAIR_WEIGHTS', 'none')]
    quiet = ['--no-png', '--no-color', '--no-depth', '--no-ply']
    sets = chosen_sets()
    modes = os.environ['MODES'].split() if 'MODES' in os.environ else MODES
    triples = os.environ.get('TRIPLES', '135').split()
    for t in triples:
        parse_triple(t)  # exits naming an unknown triple
    unknown = [m for m in modes if m not in MODES]
    if unknown:
        sys.exit(f'MODES: unknown {" ".join(unknown)} (modes are {" ".join(MODES)})')
    for s, mode, triple in ((s, m, t) for s in sets for m in modes for t in triples):
        suffix = '' if triple == '135' else '@' + triple
        d = os.path.join(out, mode, os.path.basename(s) + suffix)
        if os.path.exists(os.path.join(d, 'done')):
            continue
        views = triple_views(out, s, triple, mode)
        precision = os.environ.get('PRECISION', 'fp32')
        runs = {'net': ['--method', 'net', '--matcher-agreement', '0', '--precision', precision,
                        '--hints', os.environ.get('HINTS', 'auto')] + weights,
                'sgm': ['--method', 'tri-sgm'] + MATCHER,
                'fill': ['--method', 'tri-sgm', '--fill'] + MATCHER}
        for name, args in runs.items():
            subprocess.run([tool, '--threads', '2', 'infer', '--out', os.path.join(d, name)] +
                           views + args + quiet, check=True, capture_output=True)
        open(os.path.join(d, 'done'), 'w').close()
        print('done', mode, s + suffix, flush=True)


def load(cand, s, mode):
    d = os.path.join(cand, mode, os.path.basename(s))
    if not os.path.exists(os.path.join(d, 'done')):
        sys.exit(f'{d}: no candidates (run dump first)')
    name, triple, factor = split_set(s)
    left, _, _, truth, divisor, mirrored = TRIPLES[triple]
    gt = Image.open(f'{DATA}/{name}/disp{truth}.png')
    gt = gt.transpose(Image.FLIP_LEFT_RIGHT) if mirrored else gt
    if factor != 1:  # nearest, as tristereo's rescale resizes the ground truth
        gt = gt.resize(scaled_size(gt, factor), Image.NEAREST)
    r = {'gt': np.asarray(gt, np.float32) * factor / divisor,
         'left': np.asarray(view(name, left, mirrored, factor), np.float32) / 255}
    for k in ('net', 'sgm', 'fill'):
        r[k] = tristereo.read_pfm(os.path.join(d, k, 'disparity.pfm'))
        c = os.path.join(d, k, 'confidence.pfm')
        if os.path.exists(c):
            r[k + '_c'] = tristereo.read_pfm(c)
    return r


def metrics(pred, gt):
    """EPE, D1 %, bad-2 %, > 20 px %, as tristereo eval (0 < gt < 192)."""
    m = (gt > 0) & (gt < 192)
    e, g = np.abs(pred[m] - gt[m]), gt[m]
    return np.array([e.mean(), 100 * ((e > 3) & (e > 0.05 * g)).mean(), 100 * (e > 2).mean(),
                     100 * (e > 20).mean()])


def show(label, rows):
    print(f'{label:28s}', ' '.join(f'{v:7.3f}' for v in np.mean(rows, 0)))


def nearest_kept(d, kept, axis, reverse):
    """Each pixel's nearest kept value before it along `axis` (after it with `reverse`); 0: none."""
    a, k = (d, kept) if axis == 1 else (d.T, kept.T)
    if reverse:
        a, k = a[:, ::-1], k[:, ::-1]
    idx = np.maximum.accumulate(np.where(k, np.arange(a.shape[1])[None], -1), axis=1)
    out = np.where(idx >= 0, np.take_along_axis(a, np.maximum(idx, 0), 1), 0)
    if reverse:
        out = out[:, ::-1]
    return out if axis == 1 else out.T


def background(sgm):
    """tri-sgm's holes filled as tristereo fills them (fill_holes_with_background): the smaller of
    the nearest kept values left and right along the row, a row's ends their one neighbour."""
    kept = sgm > 0
    left, right = (nearest_kept(sgm, kept, 1, rev) for rev in (False, True))
    both = (left > 0) & (right > 0)
    return np.where(kept, sgm, np.where(both, np.minimum(left, right), np.maximum(left, right)))



if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    dump(sys.argv[1])
