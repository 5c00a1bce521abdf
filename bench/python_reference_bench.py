"""Times the Python research-code TriStereoNet (python/tristereo_reference.py: PyTorch,
the cost volume built by a Python loop over disparities, fp32) on random inputs, and prints one
JSON line: median seconds and peak resident memory. Run by `tristereo bench`, one process per
size so that the memory figure is that size's own."""
import argparse
import json
import os
import resource
import statistics
import sys
import time

import torch

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', 'python'))
from tristereo_reference import TriStereoNet  # noqa: E402


def main():
    p = argparse.ArgumentParser()
    p.add_argument('--height', type=int, required=True)
    p.add_argument('--width', type=int, required=True)
    p.add_argument('--maxdisp', type=int, default=192)
    p.add_argument('--runs', type=int, default=3)
    p.add_argument('--threads', type=int, default=2)
    p.add_argument('--train', action='store_true', help='time a training step instead')
    a = p.parse_args()
    torch.set_num_threads(a.threads)
    torch.manual_seed(0)
    net = TriStereoNet(maxdisp=a.maxdisp)
    views = [torch.rand(1, 3, a.height, a.width) for _ in range(3)]
    times = []
    if a.train:
        net.train()
        opt = torch.optim.Adam(net.parameters(), lr=1e-3)
        gt = torch.rand(1, a.height, a.width) * (a.maxdisp - 1)
        for i in range(a.runs + 1):
            t = time.perf_counter()
            outs = net(*views)
            loss = sum(w * F_huber(o, gt) for w, o in zip((0.5, 1.0), outs))
            opt.zero_grad()
            loss.backward()
            opt.step()
            if i:
                times.append(time.perf_counter() - t)
    else:
        net.eval()
        with torch.no_grad():
            for i in range(a.runs + 1):
                t = time.perf_counter()
                net(*views)
                if i:
                    times.append(time.perf_counter() - t)
    peak_mb = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0
    print(json.dumps({'median_s': statistics.median(times), 'times_s': times,
                      'peak_rss_mb': peak_mb, 'torch': torch.__version__}))


def F_huber(pred, gt, delta=0.25):
    e = (pred - gt).abs()
    return torch.where(e < delta, 0.5 * e ** 2, delta * (e - 0.5 * delta)).mean()


if __name__ == '__main__':
    main()
