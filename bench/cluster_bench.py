"""Throughput of tristereo_cluster: samples/s of one process, and of LocalClusters of 1..N workers.

    PYTHONPATH=build/python /usr/bin/python3 bench/cluster_bench.py FRAMES_DIR [--workers 2]
        [--method tri-sgm] [--maxdisp 128] [--out DIR]

FRAMES_DIR holds left/, middle/, right/ as `tristereo infer --frames` reads them. Each
configuration writes its outputs under --out (a temporary folder by default). A worker of W
runs with (cores / W) threads, so that every configuration uses the whole machine.
"""
import argparse
import os
import shutil
import sys
import tempfile
import time

import distributed
import tristereo_cluster


def timed(client, frames, out, method, settings):
    shutil.rmtree(out, ignore_errors=True)
    start = time.monotonic()
    ids = tristereo_cluster.run(client, {"kind": "frames", "root": frames}, out, method=method,
                                progress=None, **settings)
    return len(ids), time.monotonic() - start


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("frames")
    parser.add_argument("--workers", type=int, default=2, help="largest cluster (default 2)")
    parser.add_argument("--method", default="tri-sgm")
    parser.add_argument("--maxdisp", type=int, default=128)
    parser.add_argument("--out", default=None)
    a = parser.parse_args()
    cores = os.cpu_count() or 1
    out = a.out or tempfile.mkdtemp(prefix="cluster_bench_")
    print(f"{a.method}, maxdisp {a.maxdisp}, {cores} cores, frames {a.frames}")
    n, seconds = timed(None, a.frames, os.path.join(out, "serial"), a.method,
                       {"maxdisp": a.maxdisp, "threads": cores})
    print(f"one process, {cores} threads: {n} samples in {seconds:.1f} s, {n / seconds:.2f}/s")
    for workers in range(1, a.workers + 1):
        threads = max(1, cores // workers)
        with tristereo_cluster.local_cluster(workers) as cluster, \
                distributed.Client(cluster) as client:
            n, seconds = timed(client, a.frames, os.path.join(out, f"workers{workers}"), a.method,
                               {"maxdisp": a.maxdisp, "threads": threads})
        print(f"{workers} worker(s) x {threads} thread(s): {n} samples in {seconds:.1f} s, "
              f"{n / seconds:.2f}/s ({n / seconds / workers:.2f}/s per worker)")
    if not a.out:
        shutil.rmtree(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
