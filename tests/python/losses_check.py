"""The training losses computed independently in PyTorch on tensors written by the C++ test."""
import sys

import torch
import torch.nn.functional as F


def huber(pred, gt, valid, delta):
    e = (pred - gt).abs()
    per = torch.where(e < delta, 0.5 * e ** 2, delta * (e - 0.5 * delta))
    return per[valid].mean()


def warp(img, disp):
    b, _, h, w = img.shape
    xs = torch.arange(w, dtype=disp.dtype).view(1, 1, w).expand(b, h, w) - disp
    ys = torch.arange(h, dtype=disp.dtype).view(1, h, 1).expand(b, h, w)
    grid = torch.stack((2 * xs / (w - 1) - 1, 2 * ys / (h - 1) - 1), 3)
    return F.grid_sample(img, grid, mode='bilinear', padding_mode='zeros', align_corners=True), \
        (xs >= 0) & (xs <= w - 1)


def ssim(x, y):
    pool = torch.nn.Sequential(torch.nn.ReflectionPad2d(1), torch.nn.AvgPool2d(3, 1))
    mx, my = pool(x), pool(y)
    sx, sy, sxy = pool(x * x) - mx ** 2, pool(y * y) - my ** 2, pool(x * y) - mx * my
    c1, c2 = 0.01 ** 2, 0.03 ** 2
    return (2 * mx * my + c1) * (2 * sxy + c2) / ((mx ** 2 + my ** 2 + c1) * (sx + sy + c2))


def main(path):
    d = torch.load(path)
    recon, inside = warp(d['right'], d['disp'])
    per = (0.85 * ((1 - ssim(d['left'], recon)) / 2).clamp(0, 1) +
           0.15 * (d['left'] - recon).abs()).mean(1)
    photometric = per[inside].mean()
    img = d['left']
    disp = d['disp'].unsqueeze(1)
    dx = (disp[..., 1:] - disp[..., :-1]).abs()
    dy = (disp[..., 1:, :] - disp[..., :-1, :]).abs()
    ix = (img[..., 1:] - img[..., :-1]).abs().mean(1, keepdim=True)
    iy = (img[..., 1:, :] - img[..., :-1, :]).abs().mean(1, keepdim=True)
    smooth = (dx * torch.exp(-ix)).mean() + (dy * torch.exp(-iy)).mean()
    ok = True
    for name, ours in (('huber', huber(d['disp'], d['gt'], d['valid'], 0.25)),
                       ('photometric', photometric), ('smoothness', smooth)):
        diff = abs(ours.item() - d[name].item())
        print(f'{name}: python {ours.item():.7f} c++ {d[name].item():.7f} diff {diff:.2g}')
        ok = ok and diff < 1e-5
    return 0 if ok else 1


if __name__ == '__main__':
    sys.exit(main(sys.argv[1]))
