"""What each extra camera buys: multi-view tri-sgm on the Middlebury multi-view sets.

    PYTHONPATH=build/python /usr/bin/python3 bench/multi_view_accuracy.py ../shared/data \
        [--sets validation|training|all] [--cost learned|census] [--threads 2]

The reference is view1 and the disparity the view1 -> view5 one (disp1 / 2 at the shared half
size); view k lies at share (k - 1) / 4 of it (view0 at -1/4, left of the reference). Every rig
is matched over the same pixels and the same range (the next multiple of 16 above 1.1 times the
set's largest disparity, as tristereo eval's classical baselines), holes filled by the
background alike; EPE and D1 over the pixels with ground truth, as tristereo eval measures them.
Prints one row per rig: the mean over the sets, and each set's EPE.
"""
import argparse
import math
import os
import sys
import time

import numpy as np
from PIL import Image

import tristereo

VALIDATION = ["middlebury2005/Art", "middlebury2005/Dolls", "middlebury2006/Baby3",
              "middlebury2006/Lampshade2"]

# The rigs: name, the views matched against view1.
RIGS = [
    ("K=2  (1,5)", [5]),
    ("K=3  (1,3,5)", [3, 5]),
    ("K=4  (1,2,3,5)", [2, 3, 5]),
    ("K=5  (1,2,3,4,5)", [2, 3, 4, 5]),
    ("K=5  (0,1,2,3,5)", [0, 2, 3, 5]),
    ("K=7  (0..6)", [0, 2, 3, 4, 5, 6]),
]


def share(view):
    return (view - 1) / 4.0


def read_set(root, name):
    folder = os.path.join(root, name)
    views = [np.asarray(Image.open(os.path.join(folder, f"view{k}.png")).convert("RGB"))
             for k in range(7)]
    gt = np.asarray(Image.open(os.path.join(folder, "disp1.png")).convert("L"),
                    dtype=np.float32) / 2.0
    return views, gt


def all_sets(root):
    return sorted(os.path.join(year, s) for year in ("middlebury2005", "middlebury2006")
                  for s in os.listdir(os.path.join(root, year)))


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("data", help="the shared data folder (middlebury2005/, middlebury2006/)")
    parser.add_argument("--sets", choices=["validation", "training", "all"], default="validation")
    parser.add_argument("--cost", choices=["learned", "census"], default="learned")
    parser.add_argument("--threads", type=int, default=2)
    a = parser.parse_args()
    sets = all_sets(a.data)
    if a.sets == "validation":
        sets = VALIDATION
    elif a.sets == "training":
        sets = [s for s in sets if s not in VALIDATION]
    rows = {name: [] for name, _ in RIGS}
    seconds = {name: 0.0 for name, _ in RIGS}
    for s in sets:
        views, gt = read_set(a.data, s)
        maxdisp = int(math.ceil(1.1 * float(gt.max()) / 16.0)) * 16
        matcher = tristereo.Matcher(maxdisp=maxdisp, threads=a.threads, cost=a.cost)
        for name, others in RIGS:
            start = time.monotonic()
            p = matcher.match_views(views[1], [(views[k], "horizontal", share(k)) for k in others])
            seconds[name] += time.monotonic() - start
            m = tristereo.metrics(p.disparity, gt, maxdisp=maxdisp)
            rows[name].append((m["epe"], m["d1"]))
            print(f"  {s:28s} {name:18s} EPE {m['epe']:.3f}  D1 {m['d1']:.2f} %", file=sys.stderr)
    print(f"{len(sets)} sets ({a.sets}), cost {a.cost}, {a.threads} threads")
    print(f"{'rig':18s} {'EPE':>7s} {'D1 %':>7s} {'s/set':>7s}  " +
          " ".join(f"{os.path.basename(s)[:10]:>10s}" for s in sets))
    for name, _ in RIGS:
        epe = np.mean([r[0] for r in rows[name]])
        d1 = np.mean([r[1] for r in rows[name]])
        print(f"{name:18s} {epe:7.3f} {d1:7.2f} {seconds[name] / len(sets):7.2f}  " +
              " ".join(f"{r[0]:10.3f}" for r in rows[name]))


if __name__ == "__main__":
    main()
