"""TriStereoNet written as PyTorch research code (GwcNet style), the independent reference the
C++ implementation is checked against. Same module names, so state dicts move both ways.

Used by the parity tests (tests/model/pytorch_parity_test.cpp) and by benchmarks; needs only
Debian's python3-torch.
"""
import math

import torch
import torch.nn as nn
import torch.nn.functional as F


def convbn(in_planes, out_planes, kernel_size, stride, pad, dilation):
    return nn.Sequential(
        nn.Conv2d(in_planes, out_planes, kernel_size=kernel_size, stride=stride,
                  padding=dilation if dilation > 1 else pad, dilation=dilation, bias=False),
        nn.BatchNorm2d(out_planes))


def convbn_3d(in_planes, out_planes, kernel_size, stride, pad, groups=1):
    return nn.Sequential(
        nn.Conv3d(in_planes, out_planes, kernel_size=kernel_size, padding=pad, stride=stride,
                  groups=groups, bias=False),
        nn.BatchNorm3d(out_planes))


class BasicBlock(nn.Module):
    def __init__(self, inplanes, planes, stride, downsample, pad, dilation):
        super().__init__()
        self.conv1 = nn.Sequential(convbn(inplanes, planes, 3, stride, pad, dilation),
                                   nn.ReLU(inplace=True))
        self.conv2 = convbn(planes, planes, 3, 1, pad, dilation)
        self.downsample = downsample

    def forward(self, x):
        out = self.conv2(self.conv1(x))
        if self.downsample is not None:
            x = self.downsample(x)
        return out + x


class FeatureExtraction(nn.Module):
    def __init__(self):
        super().__init__()
        self.inplanes = 32
        self.firstconv = nn.Sequential(convbn(3, 32, 3, 2, 1, 1), nn.ReLU(inplace=True),
                                       convbn(32, 32, 3, 1, 1, 1), nn.ReLU(inplace=True),
                                       convbn(32, 32, 3, 1, 1, 1), nn.ReLU(inplace=True))
        self.layer1 = self._make_layer(32, 3, 1, 1, 1)
        self.layer2 = self._make_layer(64, 16, 2, 1, 1)
        self.layer3 = self._make_layer(128, 3, 1, 1, 1)
        self.layer4 = self._make_layer(128, 3, 1, 1, 2)

    def _make_layer(self, planes, blocks, stride, pad, dilation):
        downsample = None
        if stride != 1 or self.inplanes != planes:
            downsample = nn.Sequential(
                nn.Conv2d(self.inplanes, planes, kernel_size=1, stride=stride, bias=False),
                nn.BatchNorm2d(planes))
        layers = [BasicBlock(self.inplanes, planes, stride, downsample, pad, dilation)]
        self.inplanes = planes
        for _ in range(1, blocks):
            layers.append(BasicBlock(self.inplanes, planes, 1, None, pad, dilation))
        return nn.Sequential(*layers)

    def forward(self, x):
        x = self.layer1(self.firstconv(x))
        l2 = self.layer2(x)
        l3 = self.layer3(l2)
        l4 = self.layer4(l3)
        return torch.cat((l2, l3, l4), dim=1)


class Hourglass(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.conv1 = nn.Sequential(convbn_3d(c, c * 2, 3, 2, 1), nn.ReLU(inplace=True))
        self.conv2 = nn.Sequential(convbn_3d(c * 2, c * 2, 3, 1, 1), nn.ReLU(inplace=True))
        self.conv3 = nn.Sequential(convbn_3d(c * 2, c * 4, 3, 2, 1), nn.ReLU(inplace=True))
        self.conv4 = nn.Sequential(convbn_3d(c * 4, c * 4, 3, 1, 1), nn.ReLU(inplace=True))
        self.conv5 = nn.Sequential(
            nn.ConvTranspose3d(c * 4, c * 2, 3, padding=1, output_padding=1, stride=2, bias=False),
            nn.BatchNorm3d(c * 2))
        self.conv6 = nn.Sequential(
            nn.ConvTranspose3d(c * 2, c, 3, padding=1, output_padding=1, stride=2, bias=False),
            nn.BatchNorm3d(c))
        self.redir1 = convbn_3d(c, c, 1, 1, 0)
        self.redir2 = convbn_3d(c * 2, c * 2, 1, 1, 0)

    def forward(self, x):
        conv2 = self.conv2(self.conv1(x))
        conv4 = self.conv4(self.conv3(conv2))
        conv5 = F.relu(self.conv5(conv4) + self.redir2(conv2), inplace=True)
        return F.relu(self.conv6(conv5) + self.redir1(x), inplace=True)


def groupwise_correlation(fea1, fea2, num_groups):
    B, C, H, W = fea1.shape
    return (fea1 * fea2).view([B, num_groups, C // num_groups, H, W]).mean(dim=2)


def build_gwc_volume(ref, target, maxdisp, num_groups):
    """The research-code way: a Python loop over disparities."""
    B, C, H, W = ref.shape
    volume = ref.new_zeros([B, num_groups, maxdisp, H, W])
    for i in range(maxdisp):
        if i > 0:
            volume[:, :, i, :, i:] = groupwise_correlation(ref[:, :, :, i:], target[:, :, :, :-i],
                                                           num_groups)
        else:
            volume[:, :, i, :, :] = groupwise_correlation(ref, target, num_groups)
    return volume.contiguous()


def vertical_gwc_volume(ref, target, maxdisp, num_groups):
    """An L-shaped rig's vertical pair (target above ref): both feature maps turned by 90 degrees
    (transposed, then mirrored, so that the match lies at x - d), the volume built, turned back."""
    def turned(f):
        return f.transpose(2, 3).flip(3)
    return build_gwc_volume(turned(ref), turned(target), maxdisp, num_groups).flip(4).transpose(3, 4)


def natural_spline_matrix(n, ratio):
    """Dense solve of the natural cubic spline system, evaluated at d / ratio."""
    a = torch.zeros(n, n, dtype=torch.float64)
    b = torch.zeros(n, n, dtype=torch.float64)  # rhs as a linear map of the knot values
    a[0, 0] = a[n - 1, n - 1] = 1.0
    for i in range(1, n - 1):
        a[i, i - 1], a[i, i], a[i, i + 1] = 1.0, 4.0, 1.0
        b[i, i - 1], b[i, i], b[i, i + 1] = 6.0, -12.0, 6.0
    if n == 1:
        return torch.ones(1, 1, dtype=torch.float64)
    m = torch.linalg.solve(a, b)  # second derivatives = m @ y
    w = torch.zeros(n, n, dtype=torch.float64)
    eye = torch.eye(n, dtype=torch.float64)
    for d in range(n):
        x = d / ratio
        i = min(int(math.floor(x)), n - 2)
        t = x - i
        u = 1 - t
        w[d] = u * eye[i] + t * eye[i + 1] + (u ** 3 - u) / 6 * m[i] + (t ** 3 - t) / 6 * m[i + 1]
    return w


def disparity_regression(x, maxdisp):
    disp_values = torch.arange(0, maxdisp, dtype=x.dtype, device=x.device).view(1, maxdisp, 1, 1)
    return torch.sum(x * disp_values, 1)


VARIANTS = {
    'pre_hg_ga': ('pre', 'ga'), 'pre_hg_avg': ('pre', 'avg'), 'pre_hg_top': ('pre', 'top'),
    'cost_add': ('cost', 'add'), 'cost_avg': ('cost', 'avg'), 'cost_max': ('cost', 'max'),
    'cost_top': ('cost', 'top'), 'cost_cat': ('cost', 'cat'), 'cost_ga': ('cost', 'ga'),
    'hg_avg': ('hg', 'avg'), 'hg_top': ('hg', 'top'), 'hg_ga': ('hg', 'ga'),
    'LM': ('LM', None), 'LR': ('LR', None),
}


def guide(volume, hints, k=10.0, c=1.0):
    """Guided stereo matching (Poggi et al. 2019) on a B x G x D x h x w volume: hints B x H x W
    (wide-scale px, <= 0 or NaN: none) as the mean of each 4 x 4 block's hints in levels (d / 4),
    and the volume times 1 - v + v * k * exp(-(d - hint)^2 / (2 c^2))."""
    b, _, d, h, w = volume.shape
    blocks = hints.reshape(b, h, 4, w, 4).permute(0, 1, 3, 2, 4).reshape(b, h, w, 16)
    valid = blocks > 0
    count = valid.sum(-1)
    mean = torch.where(valid, blocks, torch.zeros_like(blocks)).sum(-1) / count.clamp(min=1)
    v = (count > 0).to(volume.dtype)[:, None, None]
    level = (mean / 4).to(volume.dtype)[:, None, None]
    levels = torch.arange(d, dtype=volume.dtype).view(1, 1, d, 1, 1)
    return volume * (1 - v + v * k * torch.exp(-(levels - level) ** 2 / (2 * c * c)))


class GuidedAddition(nn.Module):
    def __init__(self, c):
        super().__init__()
        self.narrow = nn.Sequential(nn.Conv3d(c, c, 3, 1, 1, groups=c, bias=False),
                                    nn.BatchNorm3d(c))
        self.wide = nn.Sequential(nn.Conv3d(c, c, 3, 1, 1, groups=c, bias=False),
                                  nn.BatchNorm3d(c))

    def forward(self, n, w):
        return self.narrow(n) + self.wide(w)


def fuse(method, n, w, ga=None):
    if method == 'add':
        return n + w
    if method == 'avg':
        return (n + w) / 2
    if method == 'max':
        return torch.max(n, w)
    if method == 'top':
        return torch.topk(torch.cat((n, w), 1), n.shape[1], dim=1)[0]
    if method == 'cat':
        return torch.cat((n, w), 1)
    return ga(n, w)


class TriStereoNet(nn.Module):
    def __init__(self, maxdisp=192, variant='pre_hg_ga', ratio=2.0, num_groups=40, layout='inline'):
        """layout 'l-shaped': `middle` is Top, above Left, matched along columns."""
        super().__init__()
        if layout not in ('inline', 'l-shaped'):
            raise ValueError(f"layout '{layout}': expected inline or l-shaped")
        self.maxdisp, self.num_groups, self.ratio, self.layout = maxdisp, num_groups, ratio, layout
        self.level, self.method = VARIANTS[variant]
        self.feature_extraction = FeatureExtraction()
        dres0_in = num_groups * (2 if self.method == 'cat' else 1)
        self.dres0 = nn.Sequential(convbn_3d(dres0_in, 32, 3, 1, 1), nn.ReLU(inplace=True),
                                   convbn_3d(32, 32, 3, 1, 1), nn.ReLU(inplace=True))
        self.dres1 = nn.Sequential(convbn_3d(32, 32, 3, 1, 1), nn.ReLU(inplace=True),
                                   convbn_3d(32, 32, 3, 1, 1))
        if self.method == 'ga':
            self.ga = GuidedAddition(num_groups if self.level == 'cost' else 32)
        self.dres2 = Hourglass(32)
        self.classif0 = nn.Sequential(convbn_3d(32, 32, 3, 1, 1), nn.ReLU(inplace=True),
                                      nn.Conv3d(32, 1, 3, 1, 1, bias=False))
        self.classif1 = nn.Sequential(convbn_3d(32, 32, 3, 1, 1), nn.ReLU(inplace=True),
                                      nn.Conv3d(32, 1, 3, 1, 1, bias=False))
        self.register_buffer('alignment', natural_spline_matrix(maxdisp // 4, ratio).float(),
                             persistent=False)

    def pre_hourglass(self, volume):
        cost = self.dres0(volume)
        return self.dres1(cost) + cost

    def head(self, classif, cost, h, w):
        cost = classif(cost)
        cost = F.interpolate(cost, [self.maxdisp, h, w], mode='trilinear', align_corners=False)
        return disparity_regression(F.softmax(torch.squeeze(cost, 1), dim=1), self.maxdisp)

    def forward(self, left, middle, right, hints=None):
        D = self.maxdisp // 4
        fl = self.feature_extraction(left)
        narrow = wide = None
        if self.level != 'LR':
            fm = self.feature_extraction(middle)
            volume = vertical_gwc_volume if self.layout == 'l-shaped' else build_gwc_volume
            narrow = torch.einsum('dk,bgkhw->bgdhw', self.alignment,
                                  volume(fl, fm, D, self.num_groups))
        if self.level != 'LM':
            fr = self.feature_extraction(right)
            wide = build_gwc_volume(fl, fr, D, self.num_groups)
        if hints is not None:
            narrow = None if narrow is None else guide(narrow, hints)
            wide = None if wide is None else guide(wide, hints)
        ga = getattr(self, 'ga', None)
        after = None
        if self.level in ('LM', 'LR'):
            before = self.pre_hourglass(narrow if self.level == 'LM' else wide)
        elif self.level == 'cost':
            before = self.pre_hourglass(fuse(self.method, narrow, wide, ga))
        elif self.level == 'pre':
            before = fuse(self.method, self.pre_hourglass(narrow), self.pre_hourglass(wide), ga)
        else:
            n, w = self.pre_hourglass(narrow), self.pre_hourglass(wide)
            after = fuse(self.method, self.dres2(n), self.dres2(w), ga)
            before = (n + w) / 2
        if after is None:
            after = self.dres2(before)
        h, w = left.shape[2], left.shape[3]
        final = self.head(self.classif1, after, h, w)
        if not self.training:
            return [final]
        return [self.head(self.classif0, before, h, w), final]
