"""An L-shaped rig against its pairs and against the in-line rig of the same baselines.

    PYTHONPATH=build/python /usr/bin/python3 bench/l_shaped_accuracy.py [--binary build/tristereo]
        [--count 20] [--family shelves] [--seed 7001] [--size 512x384] [--baseline 0.386]
        [--ratio 2] [--cost learned|census] [--network] [--weights W ...]
        [--l-shaped-only] [--rows TEXT]

Renders the same scenes twice with `tristereo synth` (same seed: the same scenes and noise
draws), once L-shaped (Top above Left at b_LR / ratio) and once in line (Middle at b_LR / ratio),
then matches with multi-view tri-sgm: the L-R pair, the vertical L-T pair, the L-shaped triple,
the in-line L-M pair and the in-line triple, all over the same pixels and range (the next
multiple of 16 above 1.1 times the largest disparity of the set), holes filled alike. EPE and D1
over the pixels with ground truth, as tristereo eval measures them. --network adds the bundled
network (tristereo.Predictor(), as infer --method net runs it) on the L-R pair, on the vertical
pair alone (the views turned by 90 degrees, run as a stereo pair, the disparity turned back and
scaled by the ratio), the L-shaped and the in-line triple; --weights adds each weights file on
the L-shaped triple (its file name in the row), the same pipeline; --l-shaped-only keeps the
L-shaped triple's rows alone, --rows those whose name holds its text.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from PIL import Image

import tristereo


def render(binary, out, layout, a):
    w, h = a.size.split("x")
    subprocess.run([binary, "--threads", str(a.threads), "synth", "--out", out, "--count",
                    str(a.count), "--layout", layout, "--family", a.family, "--seed",
                    str(a.seed), "--width", w, "--height", h, "--baseline", str(a.baseline),
                    "--ratio", str(a.ratio), "--no-preview"],
                   check=True, capture_output=True)


def read_png(path):
    return np.asarray(Image.open(path).convert("RGB"))


def turned(image):
    """Turned by 90 degrees so that Top's match, below Left's pixel, lies at x - d: transposed,
    then mirrored (as the network turns the vertical pair's features)."""
    return np.ascontiguousarray(np.flip(np.swapaxes(image, 0, 1), axis=1))


def vertical_pair(net, v, ratio):
    """The network on the vertical pair alone, as a stereo pair of the turned views: its
    disparity, in Top's pixels, turned back and scaled to the L-R baseline's."""
    p = net.predict(turned(v["L"]), right=turned(v["T"]))
    back = np.ascontiguousarray(np.swapaxes(np.flip(p.disparity, axis=1), 0, 1))
    return argparse.Namespace(disparity=back * ratio)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--binary", default="build/tristereo")
    parser.add_argument("--count", type=int, default=20)
    parser.add_argument("--family", default="shelves")
    parser.add_argument("--seed", type=int, default=7001)
    parser.add_argument("--size", default="512x384")
    parser.add_argument("--baseline", type=float, default=0.386)
    parser.add_argument("--ratio", type=float, default=2.0)
    parser.add_argument("--cost", choices=["learned", "census"], default="learned")
    parser.add_argument("--threads", type=int, default=2)
    parser.add_argument("--range", type=int, default=0,
                        help="search [0, N) px (a multiple of 16; default: from the ground truth, "
                             "the next multiple of 16 above 1.1 times its largest disparity)")
    parser.add_argument("--set", action="append", default=[], metavar="NAME=VALUE",
                        help="a tri-sgm setting (tristereo.matcher_options()), as infer's option "
                             "of that name; repeat it")
    parser.add_argument("--network", action="store_true")
    parser.add_argument("--weights", nargs="*", default=[],
                        help="other weights on the L-shaped triple, beside --network's bundled")
    parser.add_argument("--l-shaped-only", action="store_true",
                        help="only the L-shaped triple's rows (tri-sgm and the networks)")
    parser.add_argument("--rows", default="",
                        help="only the rows whose name holds this text ('network L-T')")
    a = parser.parse_args()
    work = tempfile.mkdtemp(prefix="l_shaped_")
    render(a.binary, os.path.join(work, "l"), "l-shaped", a)
    render(a.binary, os.path.join(work, "i"), "inline", a)
    names = sorted(os.listdir(os.path.join(work, "l", "Left")))
    truths = [tristereo.read_pfm(os.path.join(work, "l", "Disparity", n[:-4] + ".pfm"))
              for n in names]
    maxdisp = a.range or int(math.ceil(1.1 * max(float(t.max()) for t in truths) / 16.0)) * 16
    settings = dict(s.split("=", 1) for s in a.set)
    matcher = tristereo.Matcher(maxdisp=maxdisp, threads=a.threads, cost=a.cost, **settings)
    s = 1.0 / a.ratio
    rigs = [
        ("L-R pair", lambda v: [(v["R"], "horizontal", 1.0)]),
        ("L-T pair (vertical)", lambda v: [(v["T"], "vertical", -s)]),
        ("L-shaped (L, T, R)", lambda v: [(v["R"], "horizontal", 1.0), (v["T"], "vertical", -s)]),
        ("in-line L-M pair", lambda v: [(v["M"], "horizontal", s)]),
        ("in-line (L, M, R)", lambda v: [(v["R"], "horizontal", 1.0), (v["M"], "horizontal", s)]),
    ]
    rig_l = {"layout": "l-shaped", "focal_px": 1.0, "baseline_lt": a.baseline / a.ratio,
             "baseline_lr": a.baseline, "cx": 0, "cy": 0}
    for w in a.weights:
        other = tristereo.Predictor(weights=w, maxdisp=maxdisp, threads=a.threads)
        rigs.append((f"network L-shaped ({os.path.basename(w)})",
                     lambda v, p=other: p.predict(v["L"], right=v["R"], top=v["T"], rig=rig_l)))
    if a.network:
        net = tristereo.Predictor(maxdisp=maxdisp, threads=a.threads)
        rig_i = {"focal_px": 1.0, "baseline_lm": a.baseline / a.ratio, "baseline_lr": a.baseline,
                 "cx": 0, "cy": 0}
        rigs += [
            ("network L-R pair", lambda v: net.predict(v["L"], right=v["R"])),
            ("network L-T pair (vertical)", lambda v: vertical_pair(net, v, a.ratio)),
            ("network L-shaped", lambda v: net.predict(v["L"], right=v["R"], top=v["T"], rig=rig_l)),
            ("network in-line", lambda v: net.predict(v["L"], v["M"], v["R"], rig=rig_i)),
        ]
    if a.l_shaped_only:
        rigs = [(name, views) for name, views in rigs if "L-shaped" in name]
    if a.rows:
        rigs = [(name, views) for name, views in rigs if a.rows in name]
    scores = {name: [] for name, _ in rigs}
    seconds = {name: 0.0 for name, _ in rigs}
    for n, gt in zip(names, truths):
        v = {"L": read_png(os.path.join(work, "l", "Left", n)),
             "T": read_png(os.path.join(work, "l", "Top", n)),
             "R": read_png(os.path.join(work, "l", "Right", n)),
             "M": read_png(os.path.join(work, "i", "Middle", n))}
        assert np.array_equal(v["L"], read_png(os.path.join(work, "i", "Left", n)))
        for name, views in rigs:
            start = time.monotonic()
            p = views(v) if name.startswith("network") else matcher.match_views(v["L"], views(v))
            seconds[name] += time.monotonic() - start
            m = tristereo.metrics(p.disparity, gt, valid=(gt > 0).astype(np.float32),
                                  maxdisp=maxdisp)
            scores[name].append((m["epe"], m["d1"]))
    print(f"{a.count} {a.family} scenes {a.size}, seed {a.seed}, b_LR {a.baseline} m, "
          f"ratio {a.ratio}, range {maxdisp}, cost {a.cost} ({work})")
    width = max(22, max(len(name) for name, _ in rigs))
    print(f"{'rig':{width}s} {'EPE':>7s} {'D1 %':>7s} {'s/scene':>8s}")
    for name, _ in rigs:
        e = np.mean([x[0] for x in scores[name]])
        d = np.mean([x[1] for x in scores[name]])
        print(f"{name:{width}s} {e:7.3f} {d:7.2f} {seconds[name] / len(names):8.2f}")


if __name__ == "__main__":
    main()
