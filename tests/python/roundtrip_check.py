"""Loads a state dict written by tristereo with torch.load, checks it is a plain dict of tensors
that the Python reference network accepts strictly, and saves it back with torch.save (as an
OrderedDict, like model.state_dict()) for the C++ side to compare."""
import collections
import os
import sys

import torch

# The reference network lives in python/ at the repository root (bench uses it too).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'python'))
from tristereo_reference import TriStereoNet  # noqa: E402


def main(src, dst, maxdisp):
    state = torch.load(src)
    if type(state) is not dict:
        print(f'{src}: torch.load gave {type(state).__name__}, expected dict')
        return 1
    bad = [k for k, v in state.items() if not isinstance(v, torch.Tensor)]
    if bad:
        print(f'{src}: non-tensor entries {bad[:3]}')
        return 1
    net = TriStereoNet(maxdisp=maxdisp)
    net.load_state_dict(state, strict=True)
    torch.save(collections.OrderedDict(net.state_dict()), dst)
    print(f'{len(state)} tensors loaded strictly by the Python network and saved to {dst}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1], sys.argv[2], int(sys.argv[3])))
