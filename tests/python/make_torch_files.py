"""Writes the kinds of weights files users bring, with Python's torch.save, for the C++ reader
tests, plus a text digest (key, dtype, shape, sum, first value) of each to check values by."""
import argparse
import collections
import os
import sys

import torch
import torch.nn as nn

# The reference network lives in python/ at the repository root (bench uses it too).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'python'))
from tristereo_reference import TriStereoNet  # noqa: E402


def digest(path, state):
    with open(path, 'w') as f:
        for k, v in state.items():
            flat = v.detach().reshape(-1).double()
            first = flat[0].item() if flat.numel() else 0.0
            f.write(f'{k} {str(v.dtype).replace("torch.", "")} {list(v.shape)} '
                    f'{flat.sum().item():.17g} {first:.17g}\n')


def main(out, maxdisp):
    torch.manual_seed(0)
    net = TriStereoNet(maxdisp=maxdisp)
    with torch.no_grad():
        for name, buf in net.named_buffers():
            if name.endswith('running_mean'):
                buf.normal_(0, 0.1)
    state = net.state_dict()  # an OrderedDict with _metadata: the common case
    torch.save(state, os.path.join(out, 'ordered.pt'))
    digest(os.path.join(out, 'ordered.txt'), state)

    torch.save(dict(state), os.path.join(out, 'plain.pt'))

    opt = torch.optim.Adam(net.parameters(), lr=1e-3)
    torch.save({'epoch': 3, 'model': state, 'optimizer': opt.state_dict(),
                'args': argparse.Namespace(lr=0.001, maxdisp=maxdisp), 'best': 1.25},
               os.path.join(out, 'checkpoint.pt'))

    parallel = collections.OrderedDict(('module.' + k, v) for k, v in state.items())
    torch.save({'state_dict': parallel}, os.path.join(out, 'dataparallel.pt'))

    # A GwcNet-G checkpoint: the shared parts plus modules TriStereoNet lacks, and no GA.
    gwc = collections.OrderedDict((k, v) for k, v in state.items() if not k.startswith('ga.'))
    gwc['dres3.conv1.0.0.weight'] = torch.randn(64, 32, 3, 3, 3)
    gwc['classif2.2.weight'] = torch.randn(1, 32, 3, 3, 3)
    gwc['dres0.0.0.weight'] = torch.randn(32, 52, 3, 3, 3)  # GwcNet-GC: 40 + 12 channels
    torch.save({'model': gwc}, os.path.join(out, 'gwcnet.pt'))

    # Storage sharing, views, non-contiguous tensors and other dtypes.
    base = torch.arange(24, dtype=torch.float32).reshape(4, 6)
    odd = collections.OrderedDict([
        ('transposed', base.t()), ('slice', base[1:3, 2:5]), ('whole', base),
        ('half', torch.linspace(-1, 1, 7).half()), ('bf16', torch.linspace(-2, 2, 5).bfloat16()),
        ('int64', torch.tensor([1, -2, 3 << 40])), ('scalar', torch.tensor(2.5)),
        ('param', nn.Parameter(torch.ones(3)))])
    torch.save(odd, os.path.join(out, 'odd.pt'))
    digest(os.path.join(out, 'odd.txt'), odd)
    torch.save(odd, os.path.join(out, 'legacy.pt'), _use_new_zipfile_serialization=False)
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1], int(sys.argv[2])))
