#!/usr/bin/env python3
"""scripts/validation_curve.py on a log whose answer is known: the columns rows lack show '–',
the best row (lowest score) is marked, a bad line names its file and line."""
import json
import os
import subprocess
import sys
import tempfile

script = os.path.join(sys.argv[1], "scripts", "validation_curve.py")


def run(path, *args):
    return subprocess.run([sys.executable, script, path, *args], capture_output=True, text=True)


with tempfile.TemporaryDirectory() as d:
    log = os.path.join(d, "log.jsonl")
    rows = [
        {"type": "train", "step": 10, "loss": 1.0},
        {"type": "validation", "step": 150, "epe": 2.0, "d1": 10.0, "pair_epe": 3.0,
         "pair_d1": 16.0, "score": 2.5, "trained_epe": 2.1, "trained_pair_epe": 3.2},
        {"type": "validation", "step": 300, "epe": 1.9, "d1": 9.5, "pair_epe": 3.1,
         "pair_d1": 16.1, "resized": [{"factor": 0.5, "epe": 1.4, "d1": 11.0}], "score": 2.1,
         "trained_epe": 2.0, "trained_pair_epe": 3.3},
        {"type": "validation", "step": 450, "epe": 1.95, "d1": 9.6, "pair_epe": 3.0,
         "pair_d1": 16.0, "resized": [{"factor": 0.5, "epe": 1.5, "d1": 11.5}], "score": 2.15,
         "trained_epe": 2.2, "trained_pair_epe": 3.4},
    ]
    with open(log, "w") as f:
        f.write("\n".join(json.dumps(r) for r in rows) + "\n")
    r = run(log, "--markdown")
    assert r.returncode == 0, r.stderr
    lines = r.stdout.splitlines()
    assert lines[0] == ("| step | trinocular EPE / D1 | pair EPE / D1 | x0.5 EPE / D1 | score | "
                        "trained: tri, pair |"), lines[0]
    assert lines[2] == "| 150 | 2.000 / 10.00 | 3.000 / 16.00 | – | 2.500 | 2.100, 3.200 |", lines[2]
    assert lines[3].startswith("| 300 |") and lines[3].endswith("(best) |"), lines[3]
    assert "1.400 / 11.00" in lines[3], lines[3]
    assert "(best)" not in lines[2] + lines[4], r.stdout
    with open(log, "a") as f:
        f.write("{not json\n")
    r = run(log)
    assert r.returncode != 0 and f"{log}:5:" in r.stderr, r.stderr
print("validation_curve.py: ok")
