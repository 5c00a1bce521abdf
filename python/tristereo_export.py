"""Exports the inference network as ONNX or TorchScript: the Python reference network
(tristereo_reference.py, held bitwise equal to the C++ one by the parity tests) with the weights
of a state dict written by `tristereo export`, wrapped so that the file runs on its own.

Run by `tristereo export --format onnx|torchscript`; needs Debian's python3-torch.

The exported graph takes float32 RGB images in [0, 1], N x 3 x H x W (H and W fixed at export,
N dynamic), normalises them, pads top and right to multiples of 16 as `tristereo infer` does,
and returns `disparity`, N x H x W, on the wide (Left-Right) scale. Trinocular inputs are `left`,
`middle`, `right`; pair mode takes `left`, `right` and runs with ratio 1 (the right view stands
in for the middle one); l-shaped mode takes `left`, `top`, `right` (Top above Left, matched
along columns, at b_LR / b_LT = the ratio).
"""
import argparse
import os
import sys
import warnings

import torch
import torch.nn as nn
import torch.nn.functional as F

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import tristereo_reference as ref  # noqa: E402

IMAGENET_MEAN = (0.485, 0.456, 0.406)
IMAGENET_STD = (0.229, 0.224, 0.225)


def stacked_gwc_volume(reference, target, maxdisp, num_groups):
    """The reference's cost volume as shifted correlations stacked along the disparity axis:
    the same values without in-place slice writes, which ONNX would turn into scatters."""
    planes = [ref.groupwise_correlation(reference, target, num_groups)]
    for i in range(1, maxdisp):
        c = ref.groupwise_correlation(reference[:, :, :, i:], target[:, :, :, :-i], num_groups)
        planes.append(F.pad(c, (i, 0)))
    return torch.stack(planes, 2)


class InputStatisticsNorm(nn.Module):
    """Batch norm with each sample's own statistics (`--batch-norm input`): for one image the
    training-mode batch norm of `tristereo infer`, with the learnt affine terms."""

    def __init__(self, bn):
        super().__init__()
        self.eps = bn.eps
        shape = (1, -1) + (1,) * (2 if isinstance(bn, nn.BatchNorm2d) else 3)
        self.register_buffer('weight', bn.weight.detach().reshape(shape).clone())
        self.register_buffer('bias', bn.bias.detach().reshape(shape).clone())

    def forward(self, x):
        dims = list(range(2, x.dim()))
        mean = x.mean(dims, keepdim=True)
        var = (x - mean).pow(2).mean(dims, keepdim=True)
        return (x - mean) * torch.rsqrt(var + self.eps) * self.weight + self.bias


def with_input_statistics(module):
    for name, child in module.named_children():
        if isinstance(child, (nn.BatchNorm2d, nn.BatchNorm3d)):
            setattr(module, name, InputStatisticsNorm(child))
        else:
            with_input_statistics(child)


class Deployed(nn.Module):
    """Images in [0, 1] to wide-scale disparity, padding and normalisation inside the graph."""

    def __init__(self, net, height, width, pair):
        super().__init__()
        self.net, self.height, self.width, self.pair = net, height, width, pair
        self.pad_top = (16 - height % 16) % 16
        self.pad_right = (16 - width % 16) % 16
        self.register_buffer('mean', torch.tensor(IMAGENET_MEAN).view(1, 3, 1, 1))
        self.register_buffer('std', torch.tensor(IMAGENET_STD).view(1, 3, 1, 1))

    def prepare(self, image):
        return F.pad((image - self.mean) / self.std, (0, self.pad_right, self.pad_top, 0))

    def forward(self, left, *others):
        middle, right = (others[0], others[0]) if self.pair else others
        d = self.net(self.prepare(left), self.prepare(middle), self.prepare(right))[0]
        return d[:, self.pad_top:self.pad_top + self.height, :self.width]


def build(args):
    state = torch.load(args.weights, map_location='cpu')
    ratio = 1.0 if args.mode == 'pair' else args.ratio
    layout = 'l-shaped' if args.mode == 'l-shaped' else 'inline'
    net = ref.TriStereoNet(maxdisp=args.maxdisp, variant=args.variant, ratio=ratio, layout=layout)
    net.load_state_dict({k: v.float() for k, v in state.items()}, strict=True)
    net.eval()
    if args.batch_norm == 'input':
        with_input_statistics(net)
    ref.build_gwc_volume = stacked_gwc_volume  # the same volume, in traceable form
    return Deployed(net, args.height, args.width, args.mode == 'pair').eval()


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--weights', required=True, help='state dict from `tristereo export`')
    p.add_argument('--variant', default='pre_hg_ga')
    p.add_argument('--maxdisp', type=int, default=192)
    p.add_argument('--ratio', type=float, default=2.0)
    p.add_argument('--height', type=int, required=True)
    p.add_argument('--width', type=int, required=True)
    p.add_argument('--mode', choices=['trinocular', 'pair', 'l-shaped'], default='trinocular')
    p.add_argument('--batch-norm', choices=['input', 'running'], default='input')
    p.add_argument('--format', choices=['onnx', 'torchscript'], required=True)
    p.add_argument('--opset', type=int, default=16)
    p.add_argument('--threads', type=int, default=2)
    p.add_argument('--out', required=True)
    args = p.parse_args()
    torch.set_num_threads(args.threads)
    # The tracer's notes on shapes it cannot infer statically: the sizes here are fixed.
    warnings.filterwarnings('ignore', category=UserWarning)
    warnings.filterwarnings('ignore', category=torch.jit.TracerWarning)
    model = build(args)
    names = {'pair': ['left', 'right'], 'l-shaped': ['left', 'top', 'right']}.get(
        args.mode, ['left', 'middle', 'right'])
    example = tuple(torch.rand(1, 3, args.height, args.width) for _ in names)
    with torch.no_grad():
        if args.format == 'torchscript':
            traced = torch.jit.trace(model, example, check_trace=False)
            traced.save(args.out)
        else:
            torch.onnx.export(model, example, args.out, opset_version=args.opset,
                              input_names=names, output_names=['disparity'],
                              dynamic_axes={n: {0: 'batch'} for n in names + ['disparity']},
                              do_constant_folding=True)
            import onnx
            onnx.checker.check_model(onnx.load(args.out))


if __name__ == '__main__':
    main()
