#!/usr/bin/python3
"""A learned last stage on the network's and tri-sgm's disparities: the study behind
research/training_log.md, "A learned last stage (2026-12-17)". A study, not part of the
product: nothing builds, installs or tests it.

DIR holds the candidates of the 13 training and 4 validation sets that scripts/veto_candidates.py
writes (triples and pairs: the network without its agreement step, tri-sgm unfilled and filled).

  last_stage_study.py rules DIR     hand rules between them, and the per-pixel oracles
  last_stage_study.py train DIR OUT a small dilated network that mixes tri-sgm's filled disparity
                                    with the network's (and a residual of at most RESIDUAL px),
                                    trained on the training sets' candidates, scored on both splits
  last_stage_study.py fills DIR     tri-sgm's holes filled from its nearest kept values along the
                                    row (and column), the one nearest the network's value, or the
                                    network's where none is within T px
  last_stage_study.py holes DIR     tri-sgm's holes split by their neighbours along the row: an
                                    occlusion (the right one nearer by more than 1 px) filled
                                    from the left, the others the network's (where it is
                                    confident, where the hole is wide, where it lies between the
                                    neighbours' values), else filled; per image with --per-image
  last_stage_study.py veto DIR      tri-sgm's holes filled by the background (the farther of the
                                    two nearest kept values along the row), and tri-sgm's pixels
                                    dropped into holes where the network contradicts them by more
                                    than T px, its confidence at least C and tri-sgm's below C2
  last_stage_study.py hint_blocks DIR  tri-sgm's confident pixels as hints pooled to the cost
                                    volume's 4 x 4 blocks (mean, median, nearest the centre):
                                    how far each block's hint lies from the ground truth

Environment: DATA (../shared/data), STEPS (1200), WIDTH (16), RESIDUAL (2).
Needs /usr/bin/python3 with torch, numpy and PIL, and the built `tristereo` module (build/python).
"""
import os
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
from veto_candidates import (MODES, TRAIN, VAL, background, load, metrics,  # noqa: E402
                             nearest_kept, show)


def compare(cand, candidates, on_image=None):
    """Per mode and split, the mean metrics of the maps `candidates(r)` gives (a dict, name:
    disparity) over the images; `on_image(mode, split, set, r, maps)` sees each image's."""
    for mode in MODES:
        for split, sets in (('training', TRAIN), ('validation', VAL)):
            out = {}
            for s in sets:
                r = load(cand, s, mode)
                c = candidates(r)
                for k, v in c.items():
                    out.setdefault(k, []).append(metrics(v, r['gt']))
                if on_image:
                    on_image(mode, split, s, r, c)
            print(f'== {mode} {split} ({len(sets)} images): EPE, D1 %, bad-2 %, >20 px %')
            for k, v in out.items():
                show(k, v)


def rules_candidates(r):
    gt, net, sgm, sc = r['gt'], r['net'], r['sgm'], r['sgm_c']
    valid = sgm > 0
    agree = valid & (np.abs(sgm - net) <= 1)
    c = {'network': net, 'tri-sgm filled': r['fill']}
    for t in (0.0, 0.3, 0.5):  # the default pipeline's agreement step at trust t
        c[f'agreement, trust {t}'] = np.where(agree | (valid & (sc >= t)), sgm, net)
    base = c['agreement, trust 0.3']
    for t in (0.4, 0.6):  # the network unsure: tri-sgm filled
        c[f'+ filled where conf < {t}'] = np.where(r['net_c'] < t, r['fill'], base)
    e_net = np.abs(net - gt)
    c['oracle (unfilled, network)'] = np.where(valid & (np.abs(sgm - gt) < e_net),
                                               sgm, net)
    c['oracle (filled, network)'] = np.where(np.abs(r['fill'] - gt) < e_net,
                                             r['fill'], net)
    return c


def rules(cand):
    compare(cand, rules_candidates)


class LastStage(nn.Module):
    """Left view, tri-sgm (filled, valid, confidence), network (disparity, confidence) and their
    difference in; out: filled + w (network - filled) + a residual of at most `residual` px."""

    def __init__(self, width, residual):
        super().__init__()
        layers, cin = [], 9
        for d in (1, 2, 4, 8, 16, 1):
            layers += [nn.Conv2d(cin, width, 3, padding=d, dilation=d), nn.LeakyReLU(0.1)]
            cin = width
        self.body, self.head, self.residual = nn.Sequential(*layers), nn.Conv2d(width, 2, 3,
                                                                                padding=1), residual

    def forward(self, x, fill, net):
        h = self.head(self.body(x))
        return fill + torch.sigmoid(h[:, 0]) * (net - fill) + self.residual * torch.tanh(h[:, 1])


def features(r):
    fill, net = r['fill'], r['net']
    x = np.concatenate([r['left'].transpose(2, 0, 1) - 0.5,
                        np.stack([fill / MAXDISP, (r['sgm'] > 0).astype(np.float32), r['sgm_c'],
                                  net / MAXDISP, r['net_c'], (net - fill) / 16])], 0)
    return [torch.from_numpy(a.astype(np.float32)) for a in (x, fill, net, r['gt'])]


def train(cand, out):
    torch.set_num_threads(2)
    torch.manual_seed(0)
    rng = np.random.default_rng(0)
    steps, width = int(os.environ.get('STEPS', 1200)), int(os.environ.get('WIDTH', 16))
    model = LastStage(width, float(os.environ.get('RESIDUAL', 2)))
    data = [features(load(cand, s, m)) for s in TRAIN for m in MODES]
    print(f'{sum(p.numel() for p in model.parameters())} parameters, {len(data)} images')
    opt = torch.optim.Adam(model.parameters(), 1e-3)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, 2e-3, total_steps=steps)
    crop_h, crop_w, batch = 96, 192, 4
    t0 = time.time()
    for step in range(steps):
        parts = []
        for _ in range(batch):
            x, f, n, g = data[rng.integers(len(data))]
            y0, x0 = rng.integers(g.shape[0] - crop_h), rng.integers(g.shape[1] - crop_w)
            sl = (slice(y0, y0 + crop_h), slice(x0, x0 + crop_w))
            parts.append((x[(slice(None),) + sl], f[sl], n[sl], g[sl]))
        x, f, n, g = (torch.stack(p) for p in zip(*parts))
        if rng.random() < 0.5:  # rows flipped keep the epipolar geometry
            x, f, n, g = (t.flip(-2) for t in (x, f, n, g))
        m = (g > 0) & (g < 192)
        loss = F.smooth_l1_loss(model(x, f, n)[m], g[m])
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        if step % 200 == 0 or step == steps - 1:
            print(f'step {step}: loss {loss.item():.3f} ({time.time() - t0:.0f} s)', flush=True)
    torch.save(model.state_dict(), out)
    model.eval()
    for mode in MODES:
        for split, sets in (('training', TRAIN), ('validation', VAL)):
            rows = []
            for s in sets:
                r = load(cand, s, mode)
                x, f, n, g = features(r)
                with torch.no_grad():
                    p = model(x[None], f[None], n[None])[0].numpy()
                rows.append([metrics(p, r['gt']), metrics(r['fill'], r['gt'])])
            rows = np.array(rows)
            print(f'== {mode} {split}: EPE, D1 %, bad-2 %, >20 px %')
            show('last stage', rows[:, 0])
            show('tri-sgm filled', rows[:, 1])


def fills_candidates(r):
    net, sgm = r['net'], r['sgm']
    kept = sgm > 0
    rows = [nearest_kept(sgm, kept, 1, rev) for rev in (False, True)]
    cols = [nearest_kept(sgm, kept, 0, rev) for rev in (False, True)]

    def nearest_net(cands):
        c = np.stack([np.where(x > 0, x, 1e6) for x in cands])
        i = np.argmin(np.abs(c - net[None]), 0)
        return np.take_along_axis(c, i[None], 0)[0]
    c = {'network': net, 'tri-sgm filled': r['fill'],
         'kept, else the network': np.where(kept, sgm, net)}
    for name, cands in (('row', rows), ('row and column', rows + cols)):
        p = nearest_net(cands)
        c[f'{name} value nearest the network'] = np.where(kept, sgm, p)
        for t in (4, 8):
            c[f'{name}, network beyond {t} px'] = np.where(
                kept, sgm, np.where(np.abs(p - net) > t, net, p))
    return c


def fills(cand):
    compare(cand, fills_candidates)


def holes_candidates(r):
    net, sgm, fill = r['net'], r['sgm'], r['fill']
    kept = sgm > 0
    left, right = (nearest_kept(sgm, kept, 1, rev) for rev in (False, True))
    start = left == 0  # a row's start, out of the Right view: an occlusion
    right = np.where(right > 0, right, left)
    idx = np.arange(sgm.shape[1])[None].repeat(sgm.shape[0], 0).astype(np.float32)
    xl, xr = (nearest_kept(np.where(kept, idx + 1, 0), kept, 1, rev) for rev in
              (False, True))
    width = np.where((xl > 0) & (xr > 0), xr - xl, 1e6)
    hole = ~kept
    occlusion = hole & (start | (right > left + 1))
    other = hole & ~occlusion
    between = (net >= np.minimum(left, right) - 1) & (net <= np.maximum(left, right) + 1)
    c = {'tri-sgm filled': fill, 'kept, else the network': np.where(kept, sgm, net),
         'occlusions filled, else the network': np.where(hole & ~occlusion, net, fill)}
    for t in (0.3, 0.6):
        c[f'.. else the network where conf >= {t}'] = np.where(
            other & (r['net_c'] >= t), net, fill)
    for w in (4, 16):
        c[f'.. else the network in holes >= {w} px'] = np.where(
            other & (width >= w), net, fill)
    c['.. else the network within 1 px of [l, r]'] = np.where(other & between, net, fill)
    return c


def holes(cand, per_image=False):
    def show_image(mode, split, s, r, c):
        if split == 'validation':
            bounded = c['.. else the network within 1 px of [l, r]']
            a, b = metrics(r['fill'], r['gt']), metrics(bounded, r['gt'])
            print(f'{mode} {os.path.basename(s):12s} >20 px %: tri-sgm filled {a[3]:.3f}, '
                  f'bounded holes {b[3]:.3f}')

    compare(cand, holes_candidates, show_image if per_image else None)


def veto_candidates(r):
    net, sgm, nc, sc = r['net'], r['sgm'], r['net_c'], r['sgm_c']
    left, right = (nearest_kept(sgm, sgm > 0, 1, rev) for rev in (False, True))
    c = {'tri-sgm, left fill (before)': np.where(sgm > 0, sgm, np.where(left > 0, left, right)),
         'tri-sgm, background fill': background(sgm)}
    for t in (4, 8, 12, 16, 24):
        for cn in (0.3, 0.5, 0.8):
            for cs in (0.3, 0.5, 0.7):
                vetoed = (sgm > 0) & (np.abs(net - sgm) > t) & (nc >= cn) & (sc < cs)
                c[f'veto {t} px, net >= {cn}, sgm < {cs}'] = background(np.where(vetoed, 0, sgm))
    return c


def veto(cand):
    compare(cand, veto_candidates)


def hint_blocks(cand, factor=4):
    def blocks(a):
        h, w = a.shape[0] // factor * factor, a.shape[1] // factor * factor
        return a[:h, :w].reshape(h // factor, factor, w // factor, factor).transpose(
            0, 2, 1, 3).reshape(h // factor, w // factor, factor * factor)
    yy, xx = np.meshgrid(np.arange(factor), np.arange(factor), indexing='ij')
    order = np.argsort(((yy - 1.5) ** 2 + (xx - 1.5) ** 2).ravel(), kind='stable')
    centre = [5, 6, 9, 10]  # the block's central 2 x 2
    for split, sets in (('training', TRAIN), ('validation', VAL)):
        for threshold in (0.5, 0.8):
            rows = {}
            for s in sets:
                r = load(cand, s, 'tri')
                gt, sgm = r['gt'], r['sgm']
                h = np.where((sgm > 0) & (r['sgm_c'] >= threshold), sgm, 0)
                m = (h > 0) & (gt > 0)
                rows.setdefault('hinted pixels %, of them > 2 px off %', []).append(
                    [100 * m.mean(), 100 * (np.abs(h[m] - gt[m]) > 2).mean()])
                hb, gb = blocks(h), blocks(gt)
                v = hb > 0
                n = v.sum(-1)
                g = gb[..., centre]
                gv = (g > 0).sum(-1)
                truth = np.where(gv > 0, (g * (g > 0)).sum(-1) / np.maximum(gv, 1), 0)
                sel = (n > 0) & (truth > 0)
                hbo = hb[..., order]
                values = {
                    'mean': (hb * v).sum(-1) / np.maximum(n, 1),
                    'median': np.nanmedian(np.where(v, hb, np.nan)[sel], -1),
                    'nearest the centre': np.take_along_axis(
                        hbo, np.argmax(hbo > 0, -1)[..., None], -1)[..., 0]}
                for name, val in values.items():
                    e = np.abs((val[sel] if val.ndim == 2 else val) - truth[sel])
                    rows.setdefault(f'{name}: blocks > 4 px, > 8 px off %', []).append(
                        [100 * (e > 4).mean(), 100 * (e > 8).mean()])
                spread = np.where(v, hb, -1e9).max(-1) - np.where(v, hb, 1e9).min(-1)
                rows.setdefault('blocks whose hints span > 4 px %', []).append(
                    [100 * ((n > 0) & (spread > 4)).sum() / max((n > 0).sum(), 1), 0])
            print(f'== {split}, tri-sgm confidence >= {threshold}')
            for k, v in rows.items():
                print(f'{k:44s}', ' '.join(f'{x:7.3f}' for x in np.mean(v, 0)))


if __name__ == '__main__':
    if len(sys.argv) < 3 or sys.argv[1] not in ('rules', 'train', 'fills', 'holes', 'veto',
                                                'hint_blocks'):
        sys.exit(__doc__)
    {'rules': lambda: rules(sys.argv[2]),
     'fills': lambda: fills(sys.argv[2]), 'hint_blocks': lambda: hint_blocks(sys.argv[2]),
     'holes': lambda: holes(sys.argv[2], '--per-image' in sys.argv),
     'veto': lambda: veto(sys.argv[2]),
     'train': lambda: train(sys.argv[2], sys.argv[3] if len(sys.argv) > 3 else 'last_stage.pt')
     }[sys.argv[1]]()
