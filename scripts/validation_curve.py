#!/usr/bin/env python3
"""A training run's validation curve from its log.jsonl, one row per validation.

Usage: scripts/validation_curve.py runs/NAME/log.jsonl [--markdown]

Columns: step, trinocular EPE / D1 %, pair EPE / D1 % ("pair": true), each resized validation
("resize": [...]), the selection score, and the trained weights' trinocular and pair EPE when the
recipe keeps a weight average. Plain Python (json only), so it runs beside a training run.
"""
import argparse
import json
import sys


def rows(path):
    with open(path, encoding="utf-8") as f:
        for number, line in enumerate(f, 1):
            line = line.strip()
            if not line:
                continue
            try:
                j = json.loads(line)
            except json.JSONDecodeError as e:
                sys.exit(f"{path}:{number}: not a JSON line ({e.msg})")
            if j.get("type") == "validation":
                yield j


def columns(table):
    """The columns any row has: pair, resize factors, score, trained weights."""
    return {
        "pair": any("pair_epe" in j for j in table),
        "factors": sorted({r["factor"] for j in table for r in j.get("resized", [])}, reverse=True),
        "score": any("score" in j for j in table),
        "trained": any("trained_epe" in j for j in table),
    }


def header(c):
    out = ["step", "trinocular EPE / D1"]
    if c["pair"]:
        out.append("pair EPE / D1")
    out += [f"x{f:g} EPE / D1" for f in c["factors"]]
    if c["score"]:
        out.append("score")
    if c["trained"]:
        out.append("trained: tri, pair" if c["pair"] else "trained: tri")
    return out


def cells(j, c):
    out = [str(j["step"]), f"{j['epe']:.3f} / {j['d1']:.2f}"]
    if c["pair"]:
        out.append(f"{j['pair_epe']:.3f} / {j['pair_d1']:.2f}" if "pair_epe" in j else "–")
    resized = {r["factor"]: r for r in j.get("resized", [])}
    for f in c["factors"]:
        r = resized.get(f)
        out.append(f"{r['epe']:.3f} / {r['d1']:.2f}" if r else "–")
    if c["score"]:
        out.append(f"{j['score']:.3f}" if "score" in j else "–")
    if c["trained"]:
        trained = f"{j['trained_epe']:.3f}" if "trained_epe" in j else "–"
        if c["pair"] and "trained_pair_epe" in j:
            trained += f", {j['trained_pair_epe']:.3f}"
        out.append(trained)
    return out


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("log", help="a run's log.jsonl")
    p.add_argument("--markdown", action="store_true", help="a Markdown table")
    a = p.parse_args()
    table = list(rows(a.log))
    if not table:
        sys.exit(f"{a.log}: no validation rows yet")
    best = min(table, key=lambda j: j.get("score", j["epe"]))
    sep = " | " if a.markdown else "  "
    c = columns(table)
    lines = [header(c)] + [cells(j, c) for j in table]
    for i, line in enumerate(lines):
        mark = " (best)" if i > 0 and table[i - 1] is best else ""
        text = sep.join(line) + mark
        print(f"| {text} |" if a.markdown else text)
        if a.markdown and i == 0:
            print("|" + "---|" * len(line))


if __name__ == "__main__":
    main()
