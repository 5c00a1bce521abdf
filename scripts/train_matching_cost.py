#!/usr/bin/python3
"""Trains tri-sgm's learned matching cost (src/classical/cost_network.h): a small siamese feature
network on grey patches, MC-CNN-fast's recipe (Zbontar & LeCun, JMLR 2016) on the Middlebury
multi-view sets: every view of a set against its two references (view1 with disp1, view5 with
disp5) gives a labelled pair at six baselines.

  train_matching_cost.py OUT.json [HELD_OUT ...]

trains on the 17 Middlebury 2005/2006 sets less those named HELD_OUT (scene names, e.g. Art
Dolls), scores the held-out ones (patch accuracy, and the share of pixels whose best disparity
over a whole row window is within 1 px) and writes OUT.json, the file `tristereo eval|infer
--cost learned --cost-model OUT.json` reads. Each step: a batch of Left patches, each with a
positive (the other view at the true disparity, jittered by < 0.5 px) and a negative (1.5 to 8
px away, either side); hinge loss max(0, margin + s(neg) - s(pos)) on the cosine similarity s of
the normalised features. The other view's patch is resampled at sub-pixel positions and
augmented (gain, gamma, offset, noise, blur, a small rotation) so that the cost learns what real
rigs differ by. Progress every 500 steps; Ctrl-C writes the model so far.

With RENDERED=DIR (a `tristereo synth` folder) it trains on that folder's train.txt samples
instead (Left against Middle and Right) and holds out its test.txt samples.

Environment: STEPS (20000), BATCH (256), CHANNELS (16), LAYERS (4), LR (0.002), SEED (0),
THREADS (2), DATA (../shared/data), RENDERED, POS_JITTER (0.4 px), NEG_LOW and NEG_HIGH (1.5, 8
px).
"""
import json
import math
import os
import signal
import sys
import time

import numpy as np
import torch
import torch.nn as nn
import torch.nn.functional as F
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DATA = os.environ.get('DATA', os.path.join(ROOT, '..', 'shared', 'data'))
SETS = ['middlebury2005/' + s for s in 'Art Books Dolls Laundry Moebius Reindeer'.split()] + [
    'middlebury2006/' + s for s in
    'Baby2 Baby3 Bowling2 Cloth2 Cloth3 Cloth4 Lampshade2 Midd2 Monopoly Rocks2 Wood2'.split()]
MARGIN = 0.2
FORMAT = 'tristereo-cost-network'


def env(name, default, kind=int):
    try:
        return kind(os.environ.get(name, default))
    except ValueError:
        sys.exit(f'{name}={os.environ[name]}: expected a {kind.__name__}')


# The positive's jitter and the negative's distance (px of the pair, before the longest
# baselines' scaling).
POS_JITTER = env('POS_JITTER', 0.4, float)
NEG_LOW, NEG_HIGH = env('NEG_LOW', 1.5, float), env('NEG_HIGH', 8.0, float)


def grey(path):
    """The grey image as tri-sgm sees it (OpenCV's RGB -> grey weights, rounded to 8 bit)."""
    rgb = np.asarray(Image.open(path).convert('RGB'), dtype=np.float64)
    return np.round(rgb @ np.array([0.299, 0.587, 0.114])).clip(0, 255).astype(np.float32)


def standardised(g):
    """The network's input: the grey image less its mean, over its deviation (cost_network.h)."""
    return (g - g.mean()) / max(float(g.std()), 1.0)


class Features(nn.Module):
    """3 x 3 convolutions, ReLU between them (none after the last), unit-length outputs."""

    def __init__(self, channels, layers):
        super().__init__()
        sizes = [1] + [channels] * layers
        self.convs = nn.ModuleList(nn.Conv2d(a, b, 3) for a, b in zip(sizes, sizes[1:]))

    def forward(self, x):
        for i, conv in enumerate(self.convs):
            x = conv(x)
            if i + 1 < len(self.convs):
                x = F.relu(x)
        return F.normalize(x, dim=1)


class Scene:
    """One set's standardised views and its references: (reference view, ground truth, its
    labelled pixels, and for each other view the factor of the ground truth that is its shift:
    the other view matches the reference's x at x - factor * d)."""

    def __init__(self, name, views, refs):
        self.name, self.views = name, [standardised(v) for v in views]
        self.refs = [(ref, d, *np.nonzero(d > 0), others) for ref, d, others in refs]


def middlebury_scene(name):
    """A Middlebury multi-view set: view1 (disp1) and view5 (disp5) against every other view."""
    views = [grey(f'{DATA}/{name}/view{k}.png') for k in range(7)]
    # d(view1 -> view5) = disp / 2 at this size: a quarter of that per view step.
    refs = []
    for ref in (1, 5):
        d = np.asarray(Image.open(f'{DATA}/{name}/disp{ref}.png'), dtype=np.float32) / 8
        refs.append((ref, d, {k: float(k - ref) for k in range(7) if k != ref}))
    return Scene(name, views, refs)


def read_pfm(path):
    with open(path, 'rb') as f:
        kind = f.readline().strip()
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        a = np.fromfile(f, dtype='<f4' if scale < 0 else '>f4')
    if kind != b'Pf' or a.size != w * h:
        sys.exit(f'{path}: not a one-channel PFM of {w}x{h}')
    return np.flipud(a.reshape(h, w)).astype(np.float32)


def rendered_scenes(root, split):
    """The samples `split` (train.txt or test.txt) of a `tristereo synth` folder: Left against
    Middle (d / ratio) and Right (d), occluded pixels left out."""
    ratio = json.load(open(os.path.join(root, 'rig.json')))
    ratio = ratio['baseline_lr'] / ratio['baseline_lm']
    scenes = []
    for line in open(os.path.join(root, split)):
        if not line.strip():
            continue
        left, middle, right, disp = line.split()[:4]
        d = read_pfm(os.path.join(root, disp))
        occluded = os.path.join(root, disp.replace('Disparity', 'Occlusion').replace('.pfm', '.png'))
        if os.path.exists(occluded):
            d = np.where(np.asarray(Image.open(occluded)) > 0, 0, d).astype(np.float32)
        views = [grey(os.path.join(root, v)) for v in (left, middle, right)]
        scenes.append(Scene(left, views, [(0, d, {1: 1 / ratio, 2: 1.0})]))
    return scenes


def bilinear(img, ys, xs):
    """img at float positions (rows ys, columns xs), borders replicated."""
    h, w = img.shape
    xs = np.clip(xs, 0, w - 1.001)
    ys = np.clip(ys, 0, h - 1.001)
    x0, y0 = np.floor(xs).astype(np.int64), np.floor(ys).astype(np.int64)
    fx, fy = xs - x0, ys - y0
    top = img[y0, x0] * (1 - fx) + img[y0, x0 + 1] * fx
    bottom = img[y0 + 1, x0] * (1 - fx) + img[y0 + 1, x0 + 1] * fx
    return top * (1 - fy) + bottom * fy


def augment(p, rng):
    """What two real cameras differ by, on the other view's patches (N x k x k, standardised)."""
    n = len(p)
    gain = np.exp(rng.uniform(-0.25, 0.25, (n, 1, 1)))
    gamma = np.exp(rng.uniform(-0.2, 0.2, (n, 1, 1)))
    p = np.sign(p) * np.abs(p) ** gamma * gain + rng.uniform(-0.3, 0.3, (n, 1, 1))
    blur = rng.random(n) < 0.3
    if blur.any():
        q = p[blur]
        q[:, 1:-1, 1:-1] = 0.5 * q[:, 1:-1, 1:-1] + 0.125 * (
            q[:, :-2, 1:-1] + q[:, 2:, 1:-1] + q[:, 1:-1, :-2] + q[:, 1:-1, 2:])
        p[blur] = q
    return p + rng.normal(0, 1, (n, 1, 1)) * rng.uniform(0, 0.08, (n, 1, 1)) * rng.normal(
        0, 1, p.shape)


class Sampler:
    def __init__(self, scenes, k, rng):
        self.scenes, self.k, self.rng = scenes, k, rng
        r = k // 2
        self.dy, self.dx = [a.ravel().astype(np.float32) for a in np.mgrid[-r:r + 1, -r:r + 1]]

    def batch(self, n, train=True):
        rng, k = self.rng, self.k
        left, pos, neg = [], [], []
        per = np.bincount(rng.integers(0, len(self.scenes), n), minlength=len(self.scenes))
        for scene, m in zip(self.scenes, per):
            if m == 0:
                continue
            ref, d, ys, xs, factors = scene.refs[rng.integers(0, len(scene.refs))]
            other = rng.choice(list(factors), m)
            i = rng.integers(0, len(ys), m)
            y, x = ys[i].astype(np.float32), xs[i].astype(np.float32)
            steps = np.array([factors[v] for v in other], np.float32)
            shift = steps * d[ys[i], xs[i]]  # the other view at x - shift
            far = np.abs(steps)[:, None]
            # A small rotation between the views (about the patch centre), in training only.
            angle = rng.uniform(-0.03, 0.03, (m, 1)) if train else np.zeros((m, 1), np.float32)
            px = np.cos(angle) * self.dx - np.sin(angle) * self.dy
            py = np.sin(angle) * self.dx + np.cos(angle) * self.dy
            jitter = rng.uniform(-POS_JITTER, POS_JITTER, (m, 1)) * train
            off = rng.uniform(NEG_LOW, NEG_HIGH, (m, 1)) * rng.choice([-1.0, 1.0], (m, 1))
            # The negative's distance in the pair's own pixels grows with its baseline too.
            off = off * np.maximum(1.0, far / 4)
            cy, cx = y[:, None], (x - shift)[:, None]
            lv = scene.views[ref]
            left.append(bilinear(lv, y[:, None] + self.dy, x[:, None] + self.dx))
            for out, extra in ((pos, jitter), (neg, off)):
                vals = np.empty((m, k * k), np.float32)
                for v in np.unique(other):
                    sel = other == v
                    vals[sel] = bilinear(scene.views[v], cy[sel] + py[sel],
                                         cx[sel] + extra[sel] + px[sel])
                out.append(vals)
        shape = (-1, k, k)
        left = np.concatenate(left).reshape(shape)
        pos, neg = np.concatenate(pos).reshape(shape), np.concatenate(neg).reshape(shape)
        if train:
            pos, neg = augment(pos, rng), augment(neg, rng)
        t = lambda a: torch.from_numpy(np.ascontiguousarray(a, dtype=np.float32))[:, None]
        return t(left), t(pos), t(neg)


def census(g):
    """The 9 x 7 census of a grey band (rows y-3 .. y+3 of the view, columns padded by 4): the
    centre row's bits, W x 62 booleans (a neighbour darker than the centre)."""
    c = g[3, 4:-4]
    w = len(c)
    return np.stack([g[3 + dy, 4 + dx:4 + dx + w] < c for dy in range(-3, 4) for dx in range(-4, 5)
                     if dy or dx], axis=1)


def row_accuracy(net, scenes, rows_per_scene=6, seed=1):
    """On whole rows of held-out scenes, the share of labelled pixels whose best whole shift
    (winner takes all, no aggregation) of the reference against its farthest view is within
    1 px of the truth: for the learned features, and for census distances on the same pixels."""
    rng = np.random.default_rng(seed)
    good = {'learned': 0, 'census': 0}
    total = 0
    with torch.no_grad():
        for s in scenes:
            ref, d, _, _, factors = s.refs[0]
            other = max(factors, key=lambda v: factors[v])
            d = d * factors[other]
            shifts = min(128, int(np.ceil(d.max())) + 8, d.shape[1] - 1)
            for y in rng.integers(4, d.shape[0] - 4, rows_per_scene):
                band = lambda v: np.pad(s.views[v], ((4, 4), (4, 4)), mode='edge')[y:y + 9]
                t = lambda a: torch.from_numpy(a)[None, None]
                fl, fo = net(t(band(ref)))[0, :, 0].numpy(), net(t(band(other)))[0, :, 0].numpy()
                cl, co = census(band(ref)[1:-1]), census(band(other)[1:-1])
                w = fl.shape[1]
                for kind, cost in (('learned', lambda sh: -(fl[:, sh:] * fo[:, :w - sh]).sum(0)),
                                   ('census', lambda sh: (cl[sh:] != co[:w - sh]).sum(1))):
                    best, score = np.full(w, -1), np.full(w, np.inf)
                    for sh in range(shifts):
                        c = np.full(w, np.inf)
                        c[sh:] = cost(sh)
                        better = c < score
                        score[better], best[better] = c[better], sh
                    good[kind] += int((np.abs(best - d[y]) <= 1)[d[y] > 0].sum())
                total += int((d[y] > 0).sum())
    return {k: v / max(total, 1) for k, v in good.items()}


def save(net, path, meta):
    layers = [{'weight': c.weight.detach().double().reshape(c.out_channels, -1).tolist(),
               'bias': c.bias.detach().double().tolist()} for c in net.convs]
    tmp = path + '.tmp'
    with open(tmp, 'w') as f:
        json.dump({'format': FORMAT, 'version': 1, 'kernel': 3, 'input': 'standardised grey',
                   'training': meta, 'layers': layers}, f)
    os.replace(tmp, path)


def main():
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    out, held = sys.argv[1], set(sys.argv[2:])
    known = {s.split('/')[1] for s in SETS}
    if held - known:
        sys.exit(f'unknown held-out sets: {" ".join(sorted(held - known))} (known: '
                 f'{" ".join(sorted(known))})')
    steps, batch = env('STEPS', 20000), env('BATCH', 256)
    channels, layers = env('CHANNELS', 16), env('LAYERS', 4)
    lr, seed = env('LR', 0.002, float), env('SEED', 0)
    torch.set_num_threads(env('THREADS', 2))
    torch.manual_seed(seed)
    rng = np.random.default_rng(seed)
    rendered = os.environ.get('RENDERED')
    if rendered:  # a `tristereo synth` folder: its train.txt samples, test.txt held out
        train, val = rendered_scenes(rendered, 'train.txt'), rendered_scenes(rendered, 'test.txt')
    else:
        train = [middlebury_scene(s) for s in SETS if s.split('/')[1] not in held]
        val = [middlebury_scene(s) for s in SETS if s.split('/')[1] in held]
    net = Features(channels, layers)
    k = 2 * layers + 1
    opt = torch.optim.Adam(net.parameters(), lr=lr)
    sched = torch.optim.lr_scheduler.OneCycleLR(opt, max_lr=lr, total_steps=steps,
                                                pct_start=0.05)
    sampler = Sampler(train, k, rng)
    val_batches = [Sampler(val, k, np.random.default_rng(7)).batch(2048, train=False)
                   for _ in range(2)] if val else []
    meta = {'sets': [s.name for s in train], 'first_loss': None, 'held_out': sorted(held), 'steps': 0,
            'channels': channels, 'layers': layers, 'batch': batch, 'lr': lr, 'seed': seed,
            'pos_jitter': POS_JITTER, 'neg': [NEG_LOW, NEG_HIGH]}
    stop = []
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    start, run = time.time(), 0.0
    for step in range(1, steps + 1):
        left, pos, neg = sampler.batch(batch)
        fl, fp, fn = (net(x).flatten(1) for x in (left, pos, neg))
        sp, sn = (fl * fp).sum(1), (fl * fn).sum(1)
        loss = F.relu(MARGIN + sn - sp).mean()
        opt.zero_grad()
        loss.backward()
        opt.step()
        sched.step()
        run = 0.98 * run + 0.02 * loss.item() if step > 1 else loss.item()
        if step == 1:
            meta['first_loss'] = loss.item()
        meta['steps'] = step
        if step % 500 == 0 or step == steps or stop:
            meta['loss'] = run
            line = f'step {step}/{steps} loss {run:.4f} ({time.time() - start:.0f} s)'
            if val_batches:
                with torch.no_grad():
                    acc = np.mean([float(((net(l).flatten(1) * net(p).flatten(1)).sum(1) >
                                          (net(l).flatten(1) * net(n).flatten(1)).sum(1))
                                         .float().mean()) for l, p, n in val_batches])
                line += f' held-out pair accuracy {acc:.4f}'
            print(line, flush=True)
            save(net, out, meta)
        if stop:
            break
    if val:
        acc = row_accuracy(net, val)
        meta['held_out_row_accuracy'], meta['held_out_census_row_accuracy'] = acc['learned'], acc[
            'census']
        print(f'held-out row accuracy (best shift within 1 px): learned {acc["learned"]:.4f}, '
              f'census {acc["census"]:.4f}')
    meta['seconds'] = round(time.time() - start)
    save(net, out, meta)
    print(f'wrote {out}')


if __name__ == '__main__':
    main()
