"""`tristereo export --format onnx|torchscript` against `tristereo infer`, on a real triple.

Crops Tsukuba (L/M/R = col3/4/5) to a size that is not a multiple of 16 (the graph pads), runs
`tristereo infer --precision fp32` on it, exports the bundled network as ONNX (trinocular:
checked by onnx.checker inside the export, run by ONNX Runtime through onnxruntime-node) and as
TorchScript (pair and L-shaped mode, run by torch.jit.load), and requires max |diff| <= 1e-3 px
for triples (pair mode: the tolerances below).
Run by CTest: export_check.py TRISTEREO_BINARY SOURCE_DIR WORK_DIR. With --every-mode (not in the
suite: each ONNX conversion costs about 25 s) the pair and L-shaped graphs run through ONNX
Runtime too, and the triple's through TorchScript.
"""
import json
import os
import subprocess
import sys

import numpy as np
import torch
from PIL import Image

HEIGHT, WIDTH = 136, 200
# Max |diff|, px: the export's bound of 1e-3 for a triple. Pair mode (the same volume twice) amplifies the
# runtimes' different float summation orders at a few pixels by the padded top-right corner:
# 1.6e-3 (run 5's weights) and 5.2e-3 (run 6's) measured at most, 14 of 27,200 pixels above 1e-3,
# median 1.4e-5; run 11's weights: 5.4e-3, 39 of 27,200 above 1e-3, 99.9th percentile 1.4e-3.
# It is held to 1e-2 at most, 3e-3 at the 99.9th percentile (1e-3 for triples), 1e-4 at the median.
# An L-shaped rig's turned volume sums in other orders again (the fast kernels are exact in double,
# tests/model/kernel_path_test.cpp): on the rendered scene 4.4e-3 at most, 3.7e-3 at the 99.9th
# percentile, median 1.8e-5 (843 of 27,200 above 1e-3); held to 1e-2 and 5e-3.
TOLERANCE = {'trinocular': 1e-3, 'pair': 1e-2, 'l-shaped': 1e-2}
P999_TOLERANCE = {'trinocular': 1e-3, 'pair': 3e-3, 'l-shaped': 5e-3}
MEDIAN_TOLERANCE = 1e-4


def read_pfm(path):
    with open(path, 'rb') as f:
        if f.readline().strip() != b'Pf':
            raise ValueError(f'{path}: not a one-channel PFM')
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.fromfile(f, dtype='<f4' if scale < 0 else '>f4').reshape(h, w)
    return np.flipud(data)


def run(cmd, **kw):
    r = subprocess.run(cmd, capture_output=True, text=True, **kw)
    if r.returncode != 0:
        sys.exit(f'failed ({r.returncode}): {" ".join(cmd)}\n{r.stdout}\n{r.stderr}')
    return r.stdout


def node_path(source):
    for p in (os.environ.get('NODE_PATH', ''),
              os.path.join(source, 'third_party', 'onnxruntime-node', 'node_modules')):
        if p and os.path.isdir(os.path.join(p, 'onnxruntime-node')):
            return p
    sys.exit('onnxruntime-node is not installed: run scripts/setup.sh (npm install into '
             'third_party/onnxruntime-node)')


def main():
    tristereo, source, work = sys.argv[1:4]
    every_mode = '--every-mode' in sys.argv[4:]
    os.makedirs(work, exist_ok=True)
    tsukuba = os.path.join(source, '..', 'shared', 'data', 'middlebury2001', 'tsukuba')
    if not os.path.isdir(tsukuba):
        tsukuba = os.path.join(source, 'data', 'samples', 'middlebury2001', 'tsukuba')
    views = {}

    def keep(name, image):
        image.save(os.path.join(work, f'{name}.png'))
        array = np.asarray(image, dtype=np.float32) / 255.0
        views[name] = np.ascontiguousarray(array.transpose(2, 0, 1)[None])
        views[name].tofile(os.path.join(work, f'{name}.bin'))

    for name, col in (('left', 3), ('middle', 4), ('right', 5)):
        image = Image.open(os.path.join(tsukuba, f'scene1.row3.col{col}.png')).convert('RGB')
        keep(name, image.crop((60, 50, 60 + WIDTH, 50 + HEIGHT)))
    # An L-shaped rig has no real views here: a rendered one (Top above Left), of the same size.
    rendered = os.path.join(work, 'l_shaped')
    run([tristereo, '--threads', '2', 'synth', '--out', rendered, '--count', '1', '--layout',
         'l-shaped', '--family', 'objects', '--width', str(WIDTH), '--height', str(HEIGHT),
         '--seed', '3', '--no-preview'])
    for name, folder in (('l_left', 'Left'), ('l_top', 'Top'), ('l_right', 'Right')):
        keep(name, Image.open(os.path.join(rendered, folder, '000000.png')).convert('RGB'))
    inputs = {'trinocular': ['left', 'middle', 'right'], 'pair': ['left', 'right'],
              'l-shaped': ['l_left', 'l_top', 'l_right']}

    def infer(mode):
        out = os.path.join(work, f'infer_{mode}')
        # The exported graph is the network: compared without infer's edge refinement, its
        # upscaling of small disparities, its estimate near the mode (the graph's is the
        # soft-argmin), tri-sgm's agreement and its hints.
        args = [tristereo, '--threads', '2', 'infer', '--method', 'net', '--precision', 'fp32', '--refine-radius', '0',
                '--upscale-target', '0', '--estimate-radius', '0', '--matcher-agreement', '0',
                '--hints', 'none', '--out', out]
        options = {'trinocular': ['--left', '--middle', '--right'], 'pair': ['--left', '--right'],
                   'l-shaped': ['--left', '--top', '--right']}[mode]
        for name, option in zip(inputs[mode], options):
            args += [option, os.path.join(work, name + '.png')]
        run(args)
        return read_pfm(os.path.join(out, 'disparity.pfm'))

    def export(fmt, mode):
        # A folder name a shell would run (quotes, $(...)): a path, nothing else.
        folder = os.path.join(work, "it's $(touch pwned)") if fmt == 'torchscript' else work
        os.makedirs(folder, exist_ok=True)
        out = os.path.join(folder, f'{mode}.{"onnx" if fmt == "onnx" else "ts.pt"}')
        run([tristereo, '--threads', '2', 'export', '--format', fmt, '--mode', mode,
             '--height', str(HEIGHT), '--width', str(WIDTH), '--out', out], cwd=work)
        if os.path.exists(os.path.join(work, 'pwned')) or not os.path.exists(out):
            sys.exit(f'export --out {out!r}: ran a command from the path or wrote no file')
        return out

    def onnx_runtime(model, mode):
        names = {'pair': ['left', 'right'], 'l-shaped': ['left', 'top', 'right']}.get(
            mode, ['left', 'middle', 'right'])
        out = os.path.join(work, f'ort_{mode}.bin')
        shape = f'1x3x{HEIGHT}x{WIDTH}'
        info = run(['node', os.path.join(source, 'python', 'onnx_runtime_run.js'), model, out] +
                   [f'{n}={os.path.join(work, v + ".bin")}:{shape}'
                    for n, v in zip(names, inputs[mode])],
                   env=dict(os.environ, NODE_PATH=node_path(source)))
        report = json.loads(info.strip().splitlines()[-1])
        print(f'  onnx runtime: {report["seconds"]:.2f} s')
        dims = report['dims']
        if dims != [1, HEIGHT, WIDTH]:
            sys.exit(f'{model}: output dims {dims}, expected [1, {HEIGHT}, {WIDTH}]')
        return np.fromfile(out, dtype=np.float32).reshape(HEIGHT, WIDTH)

    def torchscript(model, mode):
        torch.set_num_threads(2)
        with torch.no_grad():
            return torch.jit.load(model)(*[torch.from_numpy(views[n])
                                           for n in inputs[mode]])[0].numpy()

    failures = []
    inferred = {}  # one `tristereo infer` per mode
    # ONNX's conversion is the same for both modes (a pair is the same graph fed R as M, at ratio
    # 1), and costs about 25 s a graph on 2 cores: ONNX for the triple, TorchScript (about 10 s
    # an export) for the pair and the L-shaped rig, whose graphs the triple's does not hold.
    checks = [('onnx', 'trinocular', onnx_runtime), ('torchscript', 'pair', torchscript),
              ('torchscript', 'l-shaped', torchscript)]
    if every_mode:
        checks += [('torchscript', 'trinocular', torchscript), ('onnx', 'pair', onnx_runtime),
                   ('onnx', 'l-shaped', onnx_runtime)]
    for fmt, mode, runner in checks:
        if mode not in inferred:
            inferred[mode] = infer(mode)
        ours = inferred[mode]
        theirs = runner(export(fmt, mode), mode)
        diff = np.abs(ours - theirs)
        print(f'{fmt} {mode}: max |diff| {diff.max():.2e} px, 99.9th percentile '
              f'{np.percentile(diff, 99.9):.1e}, median {np.median(diff):.1e}, '
              f'{int((diff > 1e-3).sum())} of {diff.size} above 1e-3 '
              f'(mean disparity {ours.mean():.2f} px)')
        if not (diff.max() <= TOLERANCE[mode] and
                np.percentile(diff, 99.9) <= P999_TOLERANCE[mode] and
                np.median(diff) <= MEDIAN_TOLERANCE and ours.std() > 0.5):
            failures.append(f'{fmt} {mode}: max |diff| {diff.max()}, median {np.median(diff)}, '
                            f'disparity std {ours.std()}')
    if failures:
        sys.exit('\n'.join(failures))


if __name__ == '__main__':
    main()
