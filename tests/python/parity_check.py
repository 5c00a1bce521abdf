"""Runs the Python reference network on inputs and weights written by the C++ test and compares
its disparity with the C++ one. Exit status 0 when every case agrees within the tolerance."""
import os
import sys

import torch

# The reference network lives in python/ at the repository root (bench uses it too).
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), '..', '..', 'python'))
from tristereo_reference import TriStereoNet  # noqa: E402


def main(case_dir, tolerance):
    torch.set_num_threads(2)
    cases = torch.load(os.path.join(case_dir, 'cases.pt'))
    worst = 0.0
    for name in sorted(cases['variants'].split(',')):
        weights = torch.load(os.path.join(case_dir, name + '.pt'))
        if not isinstance(weights, dict):
            print(f'{name}: export is a {type(weights).__name__}, not a dict')
            return 1
        net = TriStereoNet(maxdisp=int(cases['maxdisp']), variant=name,
                           ratio=float(cases['ratio']))
        net.load_state_dict(weights, strict=True)
        net.eval()
        with torch.no_grad():
            disp = net(cases['left'], cases['middle'], cases['right'])[0]
        expected = cases['disp_' + name]
        diff = (disp - expected).abs().max().item()
        worst = max(worst, diff)
        print(f'{name}: max |python - c++| = {diff:.3g} px (disparity std {disp.std().item():.2f})')
        if diff > tolerance:
            return 1
    if 'hints' in cases:
        # The guided network: the same weights, cost volumes modulated around the hints.
        net = TriStereoNet(maxdisp=int(cases['maxdisp']), variant='pre_hg_ga',
                           ratio=float(cases['ratio']))
        net.load_state_dict(torch.load(os.path.join(case_dir, 'pre_hg_ga.pt')), strict=True)
        net.eval()
        with torch.no_grad():
            disp = net(cases['left'], cases['middle'], cases['right'], cases['hints'])[0]
        diff = (disp - cases['disp_guided']).abs().max().item()
        worst = max(worst, diff)
        print(f'pre_hg_ga guided: max |python - c++| = {diff:.3g} px')
        if diff > tolerance:
            return 1
    if 'disp_l_shaped' in cases:
        # An L-shaped rig: the same weights, the second view above Left.
        net = TriStereoNet(maxdisp=int(cases['maxdisp']), variant='pre_hg_ga',
                           ratio=float(cases['ratio']), layout='l-shaped')
        net.load_state_dict(torch.load(os.path.join(case_dir, 'pre_hg_ga.pt')), strict=True)
        net.eval()
        with torch.no_grad():
            disp = net(cases['left'], cases['middle'], cases['right'])[0]
        diff = (disp - cases['disp_l_shaped']).abs().max().item()
        worst = max(worst, diff)
        print(f'pre_hg_ga l-shaped: max |python - c++| = {diff:.3g} px')
        if diff > tolerance:
            return 1
    print(f'worst difference {worst:.3g} px, tolerance {tolerance}')
    return 0


if __name__ == '__main__':
    sys.exit(main(sys.argv[1], float(sys.argv[2]) if len(sys.argv) > 2 else 1e-3))
