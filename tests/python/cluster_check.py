"""tristereo_cluster (python/tristereo_cluster.py) on a LocalCluster of two worker processes.

Run by CTest: cluster_check.py TRISTEREO_BINARY MODULE_DIR SOURCE_DIR WORK_DIR.
- the serial run writes, byte for byte, what `tristereo infer --frames` writes;
- two worker processes write the serial run's outputs;
- a worker killed (SIGKILL) in the middle of a run: every sample's outputs are still written,
  equal to the serial run's, the worker is replaced, and no partial folder is left;
- a sample that cannot be read fails the run naming it, after the others are written; a dataset
  that does not open fails before any task.
"""
import filecmp
import os
import shutil
import signal
import subprocess
import sys
import threading
import time

from PIL import Image

if __name__ == "__main__":  # (the spawned workers import this file with PYTHONPATH set)
    tristereo_binary, module_dir, source, work = sys.argv[1:5]
    sys.path.insert(0, module_dir)
    os.environ["PYTHONPATH"] = module_dir  # the workers' imports
import distributed  # noqa: E402
import tristereo  # noqa: E402
import tristereo_cluster  # noqa: E402

failures = []


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)


def same_outputs(a, b):
    """Every sample folder of a and b holds the same files with the same bytes."""
    if sorted(os.listdir(a)) != sorted(os.listdir(b)):
        print(f"  {a}: {sorted(os.listdir(a))}\n  {b}: {sorted(os.listdir(b))}")
        return False
    for sample in os.listdir(a):
        files = sorted(os.listdir(os.path.join(a, sample)))
        if files != sorted(os.listdir(os.path.join(b, sample))):
            return False
        _, mismatch, errors = filecmp.cmpfiles(os.path.join(a, sample), os.path.join(b, sample),
                                               files, shallow=False)
        if mismatch or errors:
            print(f"  {sample}: {mismatch} {errors}")
            return False
    return True


def main():
    shutil.rmtree(work, ignore_errors=True)  # a rerun starts from nothing
    # A rig's frames: 16 windows of the Tsukuba triple, as a recording would give them.
    drive = os.path.join(work, "drive")
    tsukuba = os.path.join(source, "data", "samples", "middlebury2001", "tsukuba")
    for name, col in (("left", 3), ("middle", 4), ("right", 5)):
        os.makedirs(os.path.join(drive, name), exist_ok=True)
        image = Image.open(os.path.join(tsukuba, f"scene1.row3.col{col}.png")).convert("RGB")
        for i in range(16):
            x, y = 8 * i, 4 * i
            image.crop((x, y, x + 240, y + 180)).save(os.path.join(drive, name, f"{i:04d}.png"))
    settings = {"maxdisp": 32, "threads": 1}
    frames = {"kind": "frames", "root": drive}

    cli = os.path.join(work, "cli")
    subprocess.run([tristereo_binary, "infer", "--frames", drive, "--method", "tri-sgm", "--maxdisp",
                    "32", "--out", cli], check=True, capture_output=True)
    serial = os.path.join(work, "serial")
    ids = tristereo_cluster.run(None, frames, serial, progress=None, **settings)
    check(ids == [f"{i:04d}" for i in range(16)], f"the serial run gives the frames' ids: {ids[:3]}...")
    check(same_outputs(serial, cli), "the serial run writes what tristereo infer --frames writes")

    # The module's pieces the runner is made of: the dataset and the writer, and their errors.
    data = tristereo.Dataset("frames", drive)
    sample = data.sample(3)
    check(len(data) == 16 and sample["id"] == "0003" and sample["left"].shape == (180, 240, 3),
          "Dataset: the frames' count, ids and views")
    try:
        data.sample(16)
        check(False, "a sample past the end raises")
    except IndexError as e:
        check("sample 16 of a dataset of 16" in str(e), f"a sample past the end raises: {e}")
    p = tristereo.Matcher("tri-sgm", maxdisp=32, threads=1).match(
        sample["left"], sample["middle"], sample["right"])
    for call, kind, words in (
            (lambda: tristereo.write_outputs(os.path.join(work, "w"), p, sample["left"][:90], 32),
             tristereo.Error, "differ"),
            (lambda: tristereo.write_outputs(os.path.join(work, "w"), p, sample["left"], 0),
             ValueError, "maxdisp: 0"),
    ):
        try:
            call()
            check(False, f"write_outputs raises {words}")
        except kind as e:
            check(words in str(e), f"write_outputs refuses: {e}")

    with tristereo_cluster.local_cluster(2) as cluster, \
            distributed.Client(cluster) as client:
        two = os.path.join(work, "two")
        tristereo_cluster.run(client, frames, two, progress=None, **settings)
        check(same_outputs(two, serial), "two worker processes write the serial run's outputs")

        # A worker killed mid-run: the run started in a thread, one worker SIGKILLed once the
        # first sample is out (most of the run still to come).
        pids = set(client.run(os.getpid).values())
        killed = os.path.join(work, "killed")
        result = {}

        def go():
            try:
                result["ids"] = tristereo_cluster.run(client, frames, killed, progress=None,
                                                      **settings)
            except Exception as e:  # noqa: BLE001 - reported below
                result["error"] = e

        thread = threading.Thread(target=go)
        thread.start()
        deadline = time.monotonic() + 60
        while time.monotonic() < deadline and not (
                os.path.isdir(killed) and any(not n.startswith(".") for n in os.listdir(killed))):
            time.sleep(0.01)
        published = [n for n in os.listdir(killed) if not n.startswith(".")]
        victim = sorted(pids)[0]
        os.kill(victim, signal.SIGKILL)
        thread.join(120)
        check(len(published) < 16, f"the worker was killed mid-run ({len(published)} of 16 out)")
        check("error" not in result, f"the run goes on past the killed worker: {result.get('error')}")
        check(same_outputs(killed, serial), "every sample is written, equal to the serial run's")
        check(not [n for n in os.listdir(killed) if n.startswith(".")], "no partial folder is left")
        client.wait_for_workers(2, timeout=60)
        check(victim not in set(client.run(os.getpid).values()), "the killed worker was replaced")

        # A frame that cannot be read: the run fails naming it, the others are written.
        broken = os.path.join(work, "broken")
        for name in ("left", "middle", "right"):
            os.makedirs(os.path.join(broken, name), exist_ok=True)
            for i in range(3):
                shutil.copy(os.path.join(drive, name, f"{i:04d}.png"),
                        os.path.join(broken, name, f"{i:04d}.png"))
        with open(os.path.join(broken, "middle", "0001.png"), "r+b") as f:
            f.truncate(100)
        out = os.path.join(work, "broken_out")
        try:
            tristereo_cluster.run(client, {"kind": "frames", "root": broken}, out, progress=None,
                                  **settings)
            check(False, "a truncated frame fails the run")
        except RuntimeError as e:
            check("1 of 3 samples failed; sample 1" in str(e) and "0001.png" in str(e),
                  f"a truncated frame fails the run naming it: {e}")
        check(sorted(os.listdir(out)) == ["0000", "0002"], "the other samples are written")

    try:
        tristereo_cluster.run(None, {"kind": "frames", "root": os.path.join(work, "none")},
                              os.path.join(work, "none_out"), progress=None)
        check(False, "a missing dataset fails")
    except tristereo.Error as e:
        check("none" in str(e), f"a missing dataset fails before any task: {e}")
        check(not os.path.exists(os.path.join(work, "none_out")), "and writes nothing")

    # The command line: a run, and a bad value's error.
    r = subprocess.run([sys.executable, "-m", "tristereo_cluster", "--local", "2", "--frames", drive,
                        "--out", os.path.join(work, "cmd"), "--maxdisp", "32"],
                       capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=module_dir))
    check(r.returncode == 0 and "wrote 16 samples" in r.stdout, f"the command line runs: {r.stderr}")
    check(same_outputs(os.path.join(work, "cmd"), serial), "and writes the serial run's outputs")
    r = subprocess.run([sys.executable, "-m", "tristereo_cluster", "--serial", "--frames", drive,
                        "--out", os.path.join(work, "cmd2"), "--method", "tri-sgx"],
                       capture_output=True, text=True, env=dict(os.environ, PYTHONPATH=module_dir))
    check(r.returncode == 1 and "tri-sgx" in r.stderr, f"an unknown method is an error: {r.stderr}")

    print(f"{len(failures)} failure(s)")
    return 1 if failures else 0


# The workers are spawned processes that import this file again: the checks run only here.
if __name__ == "__main__":
    sys.exit(main())
