#!/usr/bin/python3
"""What a user waits for: each method's whole process for one image, against the same process
fed a stream of frames (weights and buffers loaded once), on a KITTI-size stereo pair and a
640x480 triple.

  scripts/bench_processes.py [--binary build/tristereo] [--threads 2] [--frames 4] [--runs 2]
                             [--methods net tri-sgm sgbm] [--maxdisp 128] [--json out.json]

For each input and method: the median wall time of `tristereo infer` on one image (the whole
process: loading, the first call's set-up, the work, writing), the frame rate of `infer --frames`
over --frames frames and its compute time per frame (from its --json), their ratio (what a
single image costs beyond the warm work), and the median round trip of a request to `infer
--stdin` after its first (what a robot process that sends a frame and waits for its reply
waits: reading, the work, writing), every method over the same range (--maxdisp, the
bundled weights' 128 by default). Prints a Markdown table. The inputs are the bundled
samples: KITTI 2015 000000 (1242x375 pair) and Middlebury Art resized to 640x480 (a triple).
Needs python3 with PIL (Debian's python3-pil); the machine should be otherwise idle.
"""
import argparse
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

from PIL import Image

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def inputs(work):
    """name -> {view: path}; the frames folders hold the same views under several names."""
    samples = os.path.join(ROOT, 'data', 'samples')
    kitti = os.path.join(samples, 'kitti2015', 'training')
    art = os.path.join(samples, 'middlebury2005', 'Art')
    out = {
        'KITTI pair 1242x375': {'left': os.path.join(kitti, 'image_2', '000000_10.png'),
                                'right': os.path.join(kitti, 'image_3', '000000_10.png')},
        'triple 640x480': {},
    }
    for view, name in (('left', 'view1'), ('middle', 'view3'), ('right', 'view5')):
        path = os.path.join(work, f'art640_{view}.png')
        Image.open(os.path.join(art, f'{name}.png')).convert('RGB').resize(
            (640, 480), Image.BICUBIC).save(path)
        out['triple 640x480'][view] = path
    return out


def frames_dir(work, name, views, count):
    d = os.path.join(work, 'frames_' + ''.join(c for c in name if c.isalnum()))
    for view, path in views.items():
        os.makedirs(os.path.join(d, view), exist_ok=True)
        for i in range(count):
            shutil.copy(path, os.path.join(d, view, f'{i:04d}.png'))
    return d


def run(cmd):
    t0 = time.monotonic()
    r = subprocess.run(cmd, capture_output=True, text=True)
    took = time.monotonic() - t0
    if r.returncode != 0:
        sys.exit(f'failed ({r.returncode}): {" ".join(cmd)}\n{r.stdout}\n{r.stderr}')
    return took


def served(cmd, views, count):
    """Median seconds from writing a request to reading its reply, over requests 2..count+1."""
    p = subprocess.Popen(cmd + ['--stdin'], stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                         stderr=subprocess.DEVNULL, text=True)
    trips = []
    for i in range(count + 1):
        t0 = time.monotonic()
        p.stdin.write(json.dumps(dict(views, id=f'{i:04d}')) + '\n')
        p.stdin.flush()
        reply = json.loads(p.stdout.readline() or '{"error": "no reply"}')
        if 'error' in reply:
            sys.exit(f'request {i} failed: {reply["error"]}: {" ".join(cmd)}')
        trips.append(time.monotonic() - t0)
    p.stdin.close()
    p.wait()
    return statistics.median(trips[1:])


def main():
    p = argparse.ArgumentParser(description=__doc__.split('\n\n')[0])
    p.add_argument('--binary', default=os.path.join(ROOT, 'build', 'tristereo'))
    p.add_argument('--threads', type=int, default=2)
    p.add_argument('--frames', type=int, default=4, help='frames of each stream')
    p.add_argument('--runs', type=int, default=2, help='single-image runs per case (median)')
    p.add_argument('--methods', nargs='+', default=['net', 'tri-sgm', 'sgbm'])
    p.add_argument('--maxdisp', type=int, default=128, help='every method searches [0, D)')
    p.add_argument('--json')
    a = p.parse_args()
    if a.frames < 1 or a.runs < 1 or a.threads < 1:
        sys.exit('--frames, --runs and --threads must be at least 1')
    rows, report = [], []
    with tempfile.TemporaryDirectory() as work:
        for name, views in inputs(work).items():
            frames = frames_dir(work, name, views, a.frames)
            for method in a.methods:
                base = [a.binary, '--threads', str(a.threads), 'infer', '--method', method,
                        '--maxdisp', str(a.maxdisp)]
                single = base + [x for v, path in views.items() for x in (f'--{v}', path)]
                wall = statistics.median(
                    run(single + ['--out', os.path.join(work, 'one')]) for _ in range(a.runs))
                stats = os.path.join(work, 'stream.json')
                run(base + ['--frames', frames, '--out', os.path.join(work, 'stream'),
                            '--json', stats])
                with open(stats) as f:
                    s = json.load(f)
                warm = s['compute_seconds_per_frame']
                trip = served(base + ['--out', os.path.join(work, 'served')], views, a.frames)
                rows.append(f'| {name} | {method} | {wall:.2f} | {warm:.2f} | {wall / warm:.2f} | '
                            f'{s["frames_per_second"]:.2f} | {trip:.2f} |')
                report.append({'input': name, 'method': method, 'single_image_s': wall,
                               'stream_compute_s_per_frame': warm,
                               'stream_frames_per_second': s['frames_per_second'],
                               'stream_frames': s['frames'], 'request_round_trip_s': trip,
                               'threads': a.threads,
                               'maxdisp': a.maxdisp})
                print(rows[-1], flush=True)
    print('\n| input | method | one image, whole process (s) | stream: compute per frame (s) | '
          'ratio | stream frames/s | request round trip (s) |\n|---|---|---|---|---|---|---|')
    print('\n'.join(rows))
    if a.json:
        with open(a.json, 'w') as f:
            json.dump(report, f, indent=2)


if __name__ == '__main__':
    main()
