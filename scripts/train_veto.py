#!/usr/bin/python3
"""The learned veto of tri-sgm's pixels (src/infer/veto_model.h): trained on the candidates of
the 13 training triples (or pairs), scored on both splits against the hand veto; docs/training.md,
"A learned veto".

  train_veto.py CAND OUT.json   CAND from `scripts/veto_candidates.py CAND`; OUT the model file
                                that `tristereo infer --matcher-veto-model` (triples) or
                                `--matcher-pair-veto-model` (pairs, beside the hand rule) reads

The bundled models: `scripts/train_veto.py runs/veto_study/cand data/weights/veto_triple.json`
and `MODE=pair FEATURES="matcher_confidence matcher dropped_minus_matcher texture kept_share
matcher_spread local_mean_minus_matcher" scripts/train_veto.py runs/veto_study/cand
data/weights/veto_pair.json` (CAND from `PRECISION=auto scripts/veto_candidates.py CAND`).

It trains on the training triples CAND holds (all 13, or those a k-fold folder links in: each
set's candidates from the trunk that did not train on it) and scores the validation triples of
VAL_CAND (default CAND: the candidates of the network users run). TRIPLES (default 135) adds
the training sets' other view triples that CAND holds (`veto_candidates.py` with TRIPLES).

A small perceptron on each pixel tri-sgm keeps gives the probability that tri-sgm's value is
wrong by more than 3 px; where it exceeds the model's threshold the pixel becomes a hole, which
the background fill closes. The features are those of veto_model.cpp, in its order (a change on
one side is a change on both). Environment: STEPS (8000), SEED (0), VAL_CAND (CAND), TRIPLES,
MODE (tri; pair: the stereo pairs' candidates, each view triple's Left and Right), VAL_TRIPLES
(135: which of the validation sets' triples VAL_CAND holds to score, e.g. 135x0.5 resized),
FEATURES (all: a subset in their order, e.g. tri-sgm's own seven without the network's five),
SETS (all: the training and validation sets to train on and score, as veto_candidates.py takes
them).
"""
import json
import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import veto_candidates as S  # noqa: E402

FEATURES = ['matcher_confidence', 'matcher', 'dropped_minus_matcher', 'texture', 'kept_share',
            'matcher_spread', 'local_mean_minus_matcher', 'network_confidence', 'network',
            'network_minus_matcher', 'network_matcher_distance', 'network_minus_dropped']
WRONG = 3.0  # px: the label, tri-sgm's value off by more


def box(a, k):
    """The k x k mean, borders replicated (cv::blur with BORDER_REPLICATE)."""
    t = torch.from_numpy(a.astype(np.float32))[None, None]
    return F.avg_pool2d(F.pad(t, (k // 2,) * 4, mode='replicate'), k, 1)[0, 0].numpy()


def dropped(sgm):
    """The value a kept pixel would take if dropped: the background of its nearest kept
    neighbours along the row, itself left out (the smaller of both, else the one; 0: none)."""
    kept = sgm > 0
    left = np.roll(S.nearest_kept(sgm, kept, 1, False), 1, 1)
    left[:, 0] = 0
    right = np.roll(S.nearest_kept(sgm, kept, 1, True), -1, 1)
    right[:, -1] = 0
    return np.where((left > 0) & (right > 0), np.minimum(left, right), np.maximum(left, right))


def features(r):
    net, sgm = r['net'], r['sgm']
    kept = (sgm > 0).astype(np.float32)
    grey = r['left'].mean(2)
    gx = np.abs(np.diff(grey, axis=1, append=grey[:, -1:]))
    gy = np.abs(np.diff(grey, axis=0, append=grey[-1:]))
    n = np.maximum(box(kept, 5), 1e-3)
    mean = box(sgm * kept, 5) / n
    spread = np.sqrt(np.maximum(box(sgm * sgm * kept, 5) / n - mean ** 2, 0))
    d = dropped(sgm)
    f = [r['sgm_c'], sgm / 128, np.clip((d - sgm) / 16, -4, 4), 10 * box(gx + gy, 5),
         box(kept, 9), spread / 8, np.clip((mean - sgm) / 8, -4, 4), r['net_c'], net / 128,
         np.clip((net - sgm) / 16, -4, 4), np.minimum(np.abs(net - sgm) / 16, 4),
         np.clip((net - d) / 16, -4, 4)]
    return np.stack([f[FEATURES.index(k)] for k in used_features()], -1).astype(np.float32)


def used_features():
    """FEATURES, or the subset the environment's FEATURES names (tristereo reads a model of
    any of them, in FEATURES' order)."""
    names = os.environ.get('FEATURES', ' '.join(FEATURES)).split()
    unknown = [k for k in names if k not in FEATURES]
    if unknown or not names:
        sys.exit(f'FEATURES: unknown {" ".join(unknown)} (known: {" ".join(FEATURES)})')
    return [k for k in FEATURES if k in names]


def main(cand, out):
    torch.set_num_threads(2)
    torch.manual_seed(int(os.environ.get('SEED', 0)))
    steps = int(os.environ.get('STEPS', 8000))
    xs, ys = [], []
    suffixes = ['' if t == '135' else '@' + t for t in os.environ.get('TRIPLES', '135').split()]
    mode = os.environ.get('MODE', 'tri')
    if mode not in S.MODES:
        sys.exit(f'MODE: {mode}, expected one of {" ".join(S.MODES)}')
    sets = S.chosen_sets()
    train = [s + x for s in S.TRAIN if s in sets for x in suffixes
             if os.path.isdir(os.path.join(cand, mode, os.path.basename(s) + x))]
    if not train:
        sys.exit(f'{cand}: no training triples\' candidates (run scripts/veto_candidates.py first)')
    print(f'training on {len(train)} triples: {" ".join(os.path.basename(s) for s in train)}')
    for s in train:
        r = S.load(cand, s, mode)
        gt, sgm = r['gt'], r['sgm']
        use = ((gt > 0) & (gt < 192) & (sgm > 0)).ravel()
        xs.append(features(r).reshape(-1, len(used_features()))[use])
        ys.append((np.abs(sgm - gt) > WRONG).ravel()[use].astype(np.float32))
    x, y = torch.from_numpy(np.concatenate(xs)), torch.from_numpy(np.concatenate(ys))
    print(f'{len(x)} kept pixels, {100 * y.mean().item():.2f} % wrong by > {WRONG} px', flush=True)
    model = nn.Sequential(nn.Linear(len(used_features()), 32), nn.ReLU(), nn.Linear(32, 32),
                          nn.ReLU(), nn.Linear(32, 1))
    opt = torch.optim.Adam(model.parameters(), 1e-3)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, 3e-3, total_steps=steps)
    t0 = time.time()
    for step in range(steps):
        i = torch.randint(len(x), (8192,))
        loss = F.binary_cross_entropy_with_logits(model(x[i])[:, 0], y[i])
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        if step % 2000 == 0 or step == steps - 1:
            print(f'step {step}: loss {loss.item():.4f} ({time.time() - t0:.0f} s)', flush=True)
    layers = [{'weight': m.weight.tolist(), 'bias': m.bias.tolist()}
              for m in model if isinstance(m, nn.Linear)]
    with open(out, 'w') as f:
        json.dump({'format': 'tristereo-veto-mlp', 'version': 1, 'features': used_features(),
                   'threshold': 0.5, 'layers': layers}, f)
    print('wrote', out)
    model.eval()
    val_cand = os.environ.get('VAL_CAND', cand)
    scored = [('training', train, cand)] + [
        ('validation' + (f' @{t}' if t != '135' else ''), [s + ('' if t == '135' else '@' + t)
                                                         for s in S.VAL if s in sets], val_cand)
        for t in os.environ.get('VAL_TRIPLES', '135').split()]
    for split, sets, source in scored:
        rows = {}
        for s in sets:
            r = S.load(source, s, mode)
            sgm, f = r['sgm'], features(r)
            with torch.no_grad():
                p = torch.sigmoid(model(torch.from_numpy(f.reshape(-1, f.shape[-1]))))[:, 0]
            p = p.numpy().reshape(sgm.shape)
            hand = (sgm > 0) & (np.abs(r['net'] - sgm) > 12) & (r['net_c'] >= 0.5) & (
                r['sgm_c'] < 0.5)
            maps = {'tri-sgm, background fill': S.background(sgm),
                    'hand veto (12 px, 0.5)': S.background(np.where(hand, 0, sgm)),
                    'learned veto (p > 0.5)': S.background(np.where((sgm > 0) & (p > 0.5), 0,
                                                                    sgm)),
                    'hand or learned veto': S.background(np.where(hand | ((sgm > 0) & (p > 0.5)),
                                                                  0, sgm))}
            for k, v in maps.items():
                rows.setdefault(k, []).append(S.metrics(v, r['gt']))
        label = 'triples' if mode == 'tri' else 'pairs'
        print(f'== {label}, {split} ({len(sets)} images): EPE, D1 %, bad-2 %, >20 px %')
        for k, v in rows.items():
            S.show(k, v)


if __name__ == '__main__':
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
