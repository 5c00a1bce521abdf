"""The learned cost's features computed by the training script's network (PyTorch's
convolutions) on the weights and image the C++ test wrote, against the C++ features:
  cost_network_check.py DIR   (DIR: net.json, grey.png, features.f32 as H x C x W floats)"""
import json
import os
import sys

import numpy as np
import torch
import torch.nn.functional as F
from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, 'scripts'))
import train_matching_cost as T  # noqa: E402

d = sys.argv[1]
spec = json.load(open(os.path.join(d, 'net.json')))
layers = spec['layers']
net = T.Features(len(layers[0]['weight']), len(layers))
with torch.no_grad():
    for conv, l in zip(net.convs, layers):
        conv.weight.copy_(torch.tensor(l['weight']).reshape(conv.weight.shape))
        conv.bias.copy_(torch.tensor(l['bias']))
g = np.asarray(Image.open(os.path.join(d, 'grey.png')), dtype=np.float32)
x = torch.from_numpy(T.standardised(g))[None, None]
m = len(layers)
with torch.no_grad():
    f = net(F.pad(x, (m, m, m, m), mode='replicate'))[0]  # C x H x W
expected = f.permute(1, 0, 2).numpy()  # H x C x W
got = np.fromfile(os.path.join(d, 'features.f32'), dtype=np.float32).reshape(expected.shape)
err = float(np.abs(got - expected).max())
print(f'features: largest difference {err:.2e} over {got.size} values')
sys.exit(0 if err < 1e-4 and float(np.abs(expected).max()) > 0.1 else 1)
