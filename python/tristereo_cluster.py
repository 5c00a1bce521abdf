"""tristereo over a dataset on a Dask cluster (dask.distributed): one task per sample.

    python3 -m tristereo_cluster --scheduler tcp://HOST:8786 --frames drive --out out
    python3 -m tristereo_cluster --local 2 --dataset kitti --root kitti --list val.txt --out out

or from Python, with a client of any cluster:

    import distributed, tristereo_cluster
    client = distributed.Client("tcp://HOST:8786")
    tristereo_cluster.run(client, {"kind": "frames", "root": "drive"}, "out", method="tri-sgm")

Every worker reads the samples itself (the data and `out` on a filesystem all machines share),
builds the method once (the network's weights are loaded once per worker process) and writes
each sample's outputs as `tristereo infer` writes them, into OUT/ID/. A sample's folder appears
whole: it is written under a temporary name beside it and renamed when complete, so that a
worker killed mid-sample leaves no partial output (Dask runs the sample again elsewhere, and the
temporary folders of killed workers are removed at the end of the run).
"""
import argparse
import ctypes
import os
import shutil
import sys
import time
import uuid

import tristereo

_PARTIAL = ".partial-"  # the prefix of a sample's folder while it is written

# Per worker process: the dataset and the method of a run, built on its first sample.
_built = {}


def _malloc_as_glibc_tunes_it():
    """Dask's nanny starts its workers with MALLOC_TRIM_THRESHOLD_=65536, which also fixes glibc's
    mmap threshold at 128 KiB, so that every image-sized buffer is mapped and unmapped anew: a
    695x555 tri-sgm sample took 1.07 s instead of 0.82 s (2026-12-24, bench/cluster_bench.py's
    machine). Sets the two thresholds to where glibc's own dynamic ones go."""
    if "MALLOC_TRIM_THRESHOLD_" not in os.environ or _built.get("malloc"):
        return
    try:
        libc = ctypes.CDLL(None)
        libc.mallopt(-3, 32 << 20)  # M_MMAP_THRESHOLD: glibc's dynamic maximum on 64 bits
        libc.mallopt(-1, 64 << 20)  # M_TRIM_THRESHOLD: twice it, as glibc keeps it
    except (OSError, AttributeError):  # not glibc: nothing to undo
        pass
    _built["malloc"] = True


def _classical(method):
    """Whether the registry's METHOD is a classical one (a tristereo.Matcher); net is not."""
    return any(m["name"] == method and m["classical"] for m in tristereo.methods())


def _build(dataset, method, settings):
    _malloc_as_glibc_tunes_it()
    key = (tuple(sorted(dataset.items())), method, tuple(sorted(settings.items())))
    if key not in _built:
        data = tristereo.Dataset(dataset["kind"], dataset["root"], dataset.get("list", ""))
        if _classical(method):
            runner = tristereo.Matcher(method, **settings)
        else:  # an unknown name is the Matcher's error, which names it
            known = any(m["name"] == method for m in tristereo.methods())
            runner = tristereo.Predictor(**settings) if known else tristereo.Matcher(method)
        for old in [k for k in _built if k != "malloc"]:
            del _built[old]  # one run at a time per worker: the last run's weights are let go
        _built[key] = (data, runner)
    return _built[key]


def _publish(partial, final):
    """Renames the finished folder into place, replacing an earlier run's."""
    if os.path.isdir(final):
        old = final + _PARTIAL + "old-" + uuid.uuid4().hex
        os.rename(final, old)
        os.rename(partial, final)
        shutil.rmtree(old)
    else:
        os.rename(partial, final)


def infer_sample(dataset, index, out, method, settings, rig=None):
    """Runs one sample into OUT/ID/ (what a task does on a worker); returns (id, seconds)."""
    start = time.monotonic()
    data, runner = _build(dataset, method, settings)
    s = data.sample(index)
    if _classical(method):
        p = runner.match(s["left"], s["middle"], s["right"], rig=rig)
    else:
        p = runner.predict(s["left"], s["middle"], s["right"], rig=rig)
    final = os.path.join(out, s["id"])
    partial = os.path.join(out, _PARTIAL + s["id"].replace("/", "_") + "-" + uuid.uuid4().hex)
    tristereo.write_outputs(partial, p, s["left"], runner.maxdisp, rig=rig)
    os.makedirs(os.path.dirname(final) or ".", exist_ok=True)
    _publish(partial, final)
    return s["id"], time.monotonic() - start


def remove_partial(out):
    """Removes the temporary folders that killed workers left under OUT."""
    removed = []
    for base, folders, _ in os.walk(out):
        for name in list(folders):
            if name.startswith(_PARTIAL):
                shutil.rmtree(os.path.join(base, name), ignore_errors=True)
                removed.append(os.path.join(base, name))
                folders.remove(name)
    return removed


def local_cluster(workers):
    """A LocalCluster of `workers` processes on this machine, one task at a time each, whose
    workers import tristereo and this module from where this process does and keep glibc's own
    malloc thresholds (see _malloc_as_glibc_tunes_it: 0.67 s a sample where even the restored
    fixed thresholds gave 0.82 s)."""
    import dask
    import distributed

    here = [os.path.dirname(os.path.abspath(m.__file__))
            for m in (tristereo, sys.modules[__name__])]
    os.environ["PYTHONPATH"] = os.pathsep.join(
        dict.fromkeys(here + [p for p in os.environ.get("PYTHONPATH", "").split(os.pathsep) if p]))
    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ"))
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    with dask.config.set({"distributed.nanny.pre-spawn-environ": environ}):
        return distributed.LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                        dashboard_address=None)


def _progress(done, total, start, stream):
    rate = done / max(time.monotonic() - start, 1e-9)
    left = (total - done) / rate if rate > 0 else 0
    stream.write(f"\rinfer: {done}/{total} samples, {rate:.2f}/s, {left:.0f} s left ")
    stream.flush()


def run(client, dataset, out, method="tri-sgm", rig=None, progress=sys.stderr, **settings):
    """Runs every sample of `dataset` (a dict: kind, root and for a list's layouts list) on the
    cluster of `client` (None: here, one after another), writing OUT/ID/ for each as `tristereo
    infer` does. `method`: tri-sgm, sgbm, ... (tristereo.Matcher) or net (tristereo.Predictor);
    `settings` are that class's keyword arguments (maxdisp, threads, ...). Returns the ids in the
    dataset's order. A sample that fails raises its error here once the others are done."""
    for key in ("kind", "root"):
        if key not in dataset:
            raise ValueError(f"dataset: no '{key}' (give kind and root, and list for a list)")
    unknown = set(dataset) - {"kind", "root", "list"}
    if unknown:
        raise ValueError(f"dataset: unknown key(s) {sorted(unknown)}; expected kind, root, list")
    # Paths as every worker finds them, whatever its working folder.
    dataset = {k: (os.path.abspath(v) if k in ("root", "list") and v else v)
               for k, v in dataset.items()}
    if isinstance(rig, str):
        rig = os.path.abspath(rig)
    # Checked here, before any task: the dataset opens and the method takes the settings.
    data, _ = _build(dataset, method, settings)
    total = len(data)
    os.makedirs(out, exist_ok=True)
    out = os.path.abspath(out)
    start = time.monotonic()
    ids = [None] * total
    failures = []
    if client is None:
        for index in range(total):
            ids[index], _ = infer_sample(dataset, index, out, method, settings, rig)
            if progress:
                _progress(index + 1, total, start, progress)
    else:
        import distributed

        futures = {client.submit(infer_sample, dataset, index, out, method, settings, rig,
                                 key=f"tristereo-{uuid.uuid4().hex}-{index}", pure=False): index
                   for index in range(total)}
        done = 0
        for future in distributed.as_completed(futures):
            index = futures[future]
            try:
                ids[index], _ = future.result()
            except Exception as e:  # noqa: BLE001 - reported with the sample, raised below
                failures.append((index, e))
            done += 1
            if progress:
                _progress(done, total, start, progress)
    if progress:
        progress.write("\n")
    remove_partial(out)
    if failures:
        index, error = failures[0]
        raise RuntimeError(f"{len(failures)} of {total} samples failed; sample {index}: {error}")
    return ids


def main(argv=None):
    parser = argparse.ArgumentParser(
        prog="python3 -m tristereo_cluster",
        description="Runs tristereo infer over a dataset on a Dask cluster: one task per sample, "
                    "outputs in OUT/ID/ as tristereo infer writes them.")
    where = parser.add_mutually_exclusive_group(required=True)
    where.add_argument("--scheduler", help="address of a running dask scheduler "
                                           "(tcp://host:8786)")
    where.add_argument("--local", type=int, metavar="N",
                       help="a cluster of N worker processes on this machine")
    where.add_argument("--serial", action="store_true", help="no cluster: one sample after another")
    data = parser.add_mutually_exclusive_group(required=True)
    data.add_argument("--frames", help="a rig's frames: DIR/left, DIR/middle, DIR/right")
    data.add_argument("--list", help="a list file of samples (paths relative to --root)")
    parser.add_argument("--root", default="", help="data root of --list")
    parser.add_argument("--dataset", default="carla",
                        help="layout of --list lines: carla, kitti, eisats (default carla)")
    parser.add_argument("--out", required=True, help="output folder")
    parser.add_argument("--method", default="tri-sgm",
                        help="tri-sgm (default), sgbm, ... as tristereo infer --method, or net")
    parser.add_argument("--maxdisp", type=int, help="disparity range (default: the method's)")
    parser.add_argument("--rig", help="rig.json: depth.pfm and points.ply too")
    parser.add_argument("--threads", type=int, default=1,
                        help="threads of each task (default 1: one task per core)")
    a = parser.parse_args(argv)
    dataset = ({"kind": "frames", "root": a.frames} if a.frames else
               {"kind": a.dataset, "root": a.root, "list": a.list})
    settings = {"threads": a.threads}
    if a.maxdisp is not None:
        settings["maxdisp"] = a.maxdisp
    client = cluster = None
    try:
        if a.scheduler or a.local:
            import distributed

            if a.local:
                if a.local < 1:
                    parser.error("--local: give at least 1 worker")
                cluster = local_cluster(a.local)
            client = distributed.Client(cluster or a.scheduler)
        ids = run(client, dataset, a.out, method=a.method, rig=a.rig, **settings)
    except (tristereo.Error, ValueError, RuntimeError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 1
    finally:
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
    print(f"wrote {len(ids)} samples to {a.out}")
    return 0


if __name__ == "__main__":
    # Run as the importable module, so that the tasks the workers unpickle name
    # tristereo_cluster.infer_sample rather than this process's __main__.
    import tristereo_cluster

    sys.exit(tristereo_cluster.main())
