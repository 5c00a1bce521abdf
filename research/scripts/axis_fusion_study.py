"""Does an L-shaped rig's tri-sgm gain from choosing, per pixel, between its triple's map and its
L-R pair's by their confidences? A study for the per-pixel weighting of the two axes
(docs/multi_view.md: in rooms and streets the triple loses to its own L-R pair).

    PYTHONPATH=build/python /usr/bin/python3 research/scripts/axis_fusion_study.py \
        [--count 6] [--size 384x288] [--seed 7001] [--baseline 0.1] [--families ...]

Renders L-shaped scenes with `tristereo synth` and matches each with multi-view tri-sgm three
times (the L-R pair, the L-T pair, the triple; learned cost, holes filled, the same range), then
scores fusions of those maps against the ground truth (EPE, D1 %), mean over scenes per family
and over families.
"""
import argparse
import math
import os
import subprocess
import tempfile

import numpy as np

import tristereo
from PIL import Image


def read_png(path):
    return np.asarray(Image.open(path).convert("RGB"))


def fusions(lr, tri, vt):
    """name -> disparity, from the three maps (disparity, confidence)."""
    out = {"L-R pair": lr[0], "triple": tri[0]}
    for margin in (0.0, 0.1, 0.2, 0.3):
        pick = lr[1] > tri[1] + margin
        out[f"more confident, margin {margin}"] = np.where(pick, lr[0], tri[0])
    for bound in (1.0, 3.0):
        differ = np.abs(lr[0] - tri[0]) > bound
        pick = differ & (lr[1] > tri[1])
        out[f"disagree > {bound} px: more confident"] = np.where(pick, lr[0], tri[0])
    # The vertical pair agreeing with the triple confirms it; else the L-R pair.
    agree_v = np.abs(vt[0] - tri[0]) <= 1.0
    out["triple where L-T agrees, else L-R"] = np.where(agree_v, tri[0], lr[0])
    for margin in (0.0, 0.1, 0.2):
        keep = agree_v | (tri[1] > lr[1] + margin)
        out[f"triple where L-T agrees or it is surer by {margin}, else L-R"] = np.where(
            keep, tri[0], lr[0])
    agree_h = np.abs(lr[0] - tri[0]) <= 1.0
    out["L-R where it agrees or is sure"] = np.where(agree_h | (lr[1] >= 0.5), lr[0], tri[0])
    return out


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--binary", default="build/tristereo")
    p.add_argument("--count", type=int, default=6)
    p.add_argument("--size", default="384x288")
    p.add_argument("--seed", type=int, default=7001)
    p.add_argument("--baseline", type=float, default=0.1)
    p.add_argument("--ratio", type=float, default=2.0)
    p.add_argument("--families", nargs="*", default=["shelves", "objects", "room", "street"])
    a = p.parse_args()
    w, h = a.size.split("x")
    totals = {}
    for family in a.families:
        work = tempfile.mkdtemp(prefix="axis_fusion_")
        subprocess.run([a.binary, "synth", "--out", work, "--count", str(a.count), "--layout",
                        "l-shaped", "--family", family, "--seed", str(a.seed), "--width", w,
                        "--height", h, "--baseline", str(a.baseline), "--ratio", str(a.ratio),
                        "--no-preview"], check=True, capture_output=True)
        names = sorted(os.listdir(os.path.join(work, "Left")))
        truths = [tristereo.read_pfm(os.path.join(work, "Disparity", n[:-4] + ".pfm"))
                  for n in names]
        maxdisp = int(math.ceil(1.1 * max(float(t.max()) for t in truths) / 16.0)) * 16
        matcher = tristereo.Matcher(maxdisp=maxdisp, threads=2)
        s = 1.0 / a.ratio
        scores = {}
        for n, gt in zip(names, truths):
            v = {k: read_png(os.path.join(work, d, n)) for k, d in
                 (("L", "Left"), ("T", "Top"), ("R", "Right"))}
            runs = {}
            for key, views in (("lr", [(v["R"], "horizontal", 1.0)]),
                               ("vt", [(v["T"], "vertical", -s)]),
                               ("tri", [(v["R"], "horizontal", 1.0), (v["T"], "vertical", -s)])):
                r = matcher.match_views(v["L"], views)
                runs[key] = (r.disparity, r.confidence)
            valid = (gt > 0).astype(np.float32)
            for name, d in fusions(runs["lr"], runs["tri"], runs["vt"]).items():
                m = tristereo.metrics(d, gt, valid=valid, maxdisp=maxdisp)
                scores.setdefault(name, []).append((m["epe"], m["d1"]))
        print(f"== {family}: {a.count} scenes {a.size}, seed {a.seed}, range {maxdisp}")
        for name, rows in scores.items():
            e, d1 = np.mean([r[0] for r in rows]), np.mean([r[1] for r in rows])
            totals.setdefault(name, []).append((e, d1))
            print(f"{name:40s} {e:7.3f} {d1:7.2f}")
    print(f"== mean over {len(a.families)} families")
    for name, rows in totals.items():
        print(f"{name:40s} {np.mean([r[0] for r in rows]):7.3f} {np.mean([r[1] for r in rows]):7.2f}")


if __name__ == "__main__":
    main()
