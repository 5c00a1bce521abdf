#!/usr/bin/python3
"""Where a method's end-point error comes from on the Middlebury sets: docs/training.md, "What
the last 0.87 px is made of".

  error_bands.py run DIR [INFER ARGS...]  `tristereo infer` on each set's view1/3/5 into DIR/<set>
                                          (the arguments after DIR passed on: e.g. --method
                                          tri-sgm --fill --maxdisp 128)
  error_bands.py score DIR                per set: the EPE and the share of it carried by errors
                                          under 1 px, 1-3, 3-20 and over 20 px; the signed mean
                                          of the errors under 1 px; the fractional parts of the
                                          estimates there (where sub-pixel values pile up)

Pixels with 0 < d_gt < 128, d_gt = disp1 / 2 (half size). SETS (space-separated, default the
four validation sets), DATA (../shared/data), TRISTEREO (build/tristereo).
"""
import os
import subprocess
import sys

import numpy as np
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'build', 'python'))
import tristereo  # noqa: E402

DATA = os.environ.get('DATA', os.path.join(ROOT, '..', 'shared', 'data'))
SETS = os.environ.get('SETS', 'middlebury2005/Art middlebury2005/Dolls middlebury2006/Baby3 '
                      'middlebury2006/Lampshade2').split()
BANDS = ((0, 1), (1, 3), (3, 20), (20, np.inf))


def run(out, args):
    tool = os.environ.get('TRISTEREO', os.path.join(ROOT, 'build', 'tristereo'))
    for s in SETS:
        views = [f'--{k}={DATA}/{s}/view{i}.png' for k, i in (('left', 1), ('middle', 3),
                                                              ('right', 5))]
        subprocess.run([tool, '--threads', '2', 'infer', '--out', os.path.join(
            out, os.path.basename(s)), '--no-png', '--no-color'] + views + args, check=True,
            capture_output=True)
        print('done', s, flush=True)


def score(out):
    print('set: EPE = its parts from |e| < 1, 1-3, 3-20, > 20 px | signed mean where |e| < 1 | '
          'fractional parts there, eighths from 0')
    for s in SETS:
        gt = np.asarray(Image.open(f'{DATA}/{s}/disp1.png'), dtype=np.float64) / 2
        d = np.asarray(tristereo.read_pfm(os.path.join(out, os.path.basename(s), 'disparity.pfm')),
                       dtype=np.float64)
        m = (gt > 0) & (gt < 128)
        e = (d - gt)[m]
        a = np.abs(e)
        share = [a[(a >= lo) & (a < hi)].sum() / a.size for lo, hi in BANDS]
        small = a < 1
        frac, _ = np.histogram(d[m][small] % 1, bins=8, range=(0, 1))
        print(f'{os.path.basename(s):11s} {a.mean():.3f} | ' +
              ' '.join(f'{x:.3f}' for x in share) + f' | {e[small].mean():+.3f} | ' +
              ' '.join(f'{x:.0f}' for x in 100 * frac / frac.sum()))


if __name__ == '__main__':
    if len(sys.argv) < 3 or sys.argv[1] not in ('run', 'score'):
        sys.exit(__doc__)
    if sys.argv[1] == 'run':
        run(sys.argv[2], sys.argv[3:])
    else:
        score(sys.argv[2])
