#!/usr/bin/python3
"""The validation triples seen by cameras that do not expose alike: Middle and Right views changed
by a gain, a gamma or an offset (Left as recorded), every method as users run it on the same
pixels: docs/pipeline.md, "Cameras exposed differently".

  exposure_study.py OUT   writes each variant's sets under OUT/<variant>/ (the Middlebury layout:
                          view1 as is, view3 and view5 changed, disp1 linked), runs `tristereo eval
                          --method net sgbm tri-sgm --matcher-range 128` on them, as triples and
                          with --pair-mode (OUT/<variant>[_pair].json), and prints a Markdown table
                          (EPE, D1, bad-2, share of errors > 20 px)

VARIANTS (space-separated names of the table below; default all), MODES (tri pair: which of
triples and pairs), WEIGHTS and PAIR_WEIGHTS (the
networks for triples and for pairs; default the bundled ones), DATA (../shared/data), TRISTEREO
(build/tristereo).
"""
import json
import os
import subprocess
import sys

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DATA = os.environ.get('DATA', os.path.join(ROOT, '..', 'shared', 'data'))
SETS = 'middlebury2005/Art middlebury2005/Dolls middlebury2006/Baby3 middlebury2006/Lampshade2'.split()
# name: (what it is, the change of the Middle view, the change of the Right view), on [0, 1] values
VARIANTS = {
    'as_recorded': ('as recorded', None, None),
    'right_darker': ('Right at gain 0.6', None, lambda v: 0.6 * v),
    'right_brighter': ('Right at gain 1.4 (clipped)', None, lambda v: 1.4 * v),
    'gamma': ('Middle at gamma 0.7, Right at gamma 1.5', lambda v: v ** 0.7, lambda v: v ** 1.5),
    'offset': ('Middle +0.1, Right -0.1 (clipped)', lambda v: v + 0.1, lambda v: v - 0.1),
}


def write_variant(out, name):
    _, middle, right = VARIANTS[name]
    for s in SETS:
        d = os.path.join(out, name, s)
        os.makedirs(d, exist_ok=True)
        for view, change in (('view1', None), ('view3', middle), ('view5', right)):
            src, dst = f'{DATA}/{s}/{view}.png', os.path.join(d, f'{view}.png')
            if os.path.exists(dst):
                continue
            if change is None:
                os.symlink(os.path.abspath(src), dst)
                continue
            v = np.asarray(Image.open(src).convert('RGB'), dtype=np.float64) / 255
            Image.fromarray(np.round(255 * np.clip(change(v), 0, 1)).astype(np.uint8)).save(dst)
        if not os.path.exists(os.path.join(d, 'disp1.png')):
            os.symlink(os.path.abspath(f'{DATA}/{s}/disp1.png'), os.path.join(d, 'disp1.png'))


def evaluate(out, name, pair):
    j = os.path.join(out, name + ('_pair' if pair else '') + '.json')
    if os.path.exists(j):
        return json.load(open(j))
    tool = os.environ.get('TRISTEREO', os.path.join(ROOT, 'build', 'tristereo'))
    listing = os.path.join(out, 'sets.txt')
    weights = ['--weights', os.environ['WEIGHTS']] if 'WEIGHTS' in os.environ else []
    if 'PAIR_WEIGHTS' in os.environ:
        weights += ['--pair-weights', os.environ['PAIR_WEIGHTS']]
    subprocess.run([tool, '--threads', '2', 'eval', '--dataset', 'middlebury', '--root',
                    os.path.join(out, name), '--list', listing, '--method', 'net', 'sgbm',
                    'tri-sgm', '--matcher-range', '128', '--json', j] + weights +
                   (['--pair-mode'] if pair else []), check=True,
                   capture_output=True)
    return json.load(open(j))


def main(out):
    names = os.environ.get('VARIANTS', ' '.join(VARIANTS)).split()
    modes = os.environ.get('MODES', 'tri pair').split()
    unknown = [n for n in names if n not in VARIANTS] + [m for m in modes if m not in ('tri', 'pair')]
    if unknown:
        sys.exit(f'VARIANTS/MODES: unknown {" ".join(unknown)} (variants: {" ".join(VARIANTS)}; '
                 'modes: tri pair)')
    os.makedirs(out, exist_ok=True)
    with open(os.path.join(out, 'sets.txt'), 'w') as f:
        f.write('\n'.join(SETS) + '\n')
    print('| Middle and Right views | method | triples: EPE px / D1 % / bad-2 % / > 20 px % | '
          'pairs (Left, Right) |')
    print('|---|---|---|---|')
    for name in names:
        write_variant(out, name)
        runs = [evaluate(out, name, pair) if mode in modes else None
                for mode, pair in (('tri', False), ('pair', True))]
        label = VARIANTS[name][0]
        for method, key in (('**tristereo** (default)', 'net'), ('tri-sgm', 'tri_sgm'),
                            ('SGBM, its better pair', 'sgbm')):
            cells = []
            for j in runs:
                if j is None:
                    cells.append('–')
                    continue
                m = j[j.get('sgbm_best', 'sgbm_wide') if key == 'sgbm' else key]['mean/img']
                cells.append(f"{m['epe']:.3f} / {m['d1']:.2f} / {m['bad2']:.2f} / {m['gross']:.2f}")
            print(f'| {label} | {method} | {cells[0]} | {cells[1]} |', flush=True)
            label = ''


if __name__ == '__main__':
    if len(sys.argv) != 2:
        sys.exit(__doc__)
    main(sys.argv[1])
