#!/usr/bin/python3
"""The cross-validation's table (scripts/cross_validate.sh): tri-sgm with census and with each
fold's learned cost, as triples and as pairs, from the eval JSON files in OUT.

  fold_table.py OUT [FOLD ...]     (folds: a b c d by default)

Prints, in Markdown, the mean over every held-out scene (each scored by the cost that did not
train on it), the mean of the folds' means, and each scene's EPE / D1 of both costs."""
import json
import os
import sys

METRICS = (('epe', 'EPE px', '{:.3f}'), ('d1', 'D1 %', '{:.2f}'), ('bad2', 'bad-2 %', '{:.2f}'),
           ('gross', '> 20 px %', '{:.2f}'))
COSTS = ('census', 'learned')


def rows(out, cost, mode, fold):
    path = os.path.join(out, f'{cost}_{mode}_{fold}.json')
    if not os.path.exists(path):
        return None
    j = json.load(open(path))
    return j['tri_sgm']['samples'], j['tri_sgm']['seconds_per_image']


def mean(values):
    return sum(values) / len(values) if values else float('nan')


def main():
    out = sys.argv[1]
    folds = sys.argv[2:] or list('abcd')
    for mode in ('triple', 'pair'):
        scenes, fold_means, seconds = {c: [] for c in COSTS}, {c: [] for c in COSTS}, {}
        for f in folds:
            for c in COSTS:
                r = rows(out, c, mode, f)
                if r is None:
                    continue
                samples, s = r
                scenes[c] += samples
                fold_means[c].append({k: mean([x[k] for x in samples]) for k, _, _ in METRICS})
                seconds.setdefault(c, []).append(s)
        if not scenes['census']:
            continue
        print(f'\n### {mode}s: {len(scenes["census"])} held-out scenes, folds {" ".join(folds)}\n')
        print('| cost | over | ' + ' | '.join(h for _, h, _ in METRICS) + ' | s / image |')
        print('|---|---|' + '---:|' * (len(METRICS) + 1))
        for c in COSTS:
            if not scenes[c]:
                continue
            over_scenes = {k: mean([x[k] for x in scenes[c]]) for k, _, _ in METRICS}
            over_folds = {k: mean([m[k] for m in fold_means[c]]) for k, _, _ in METRICS}
            for label, vals in (('scenes', over_scenes), ('folds', over_folds)):
                cells = [fmt.format(vals[k]) for k, _, fmt in METRICS]
                print(f'| {c} | {label} | ' + ' | '.join(cells) +
                      f' | {mean(seconds[c]):.2f} |')
        print('\n| scene | census EPE / D1 | learned EPE / D1 |')
        print('|---|---|---|')
        learned = {x['id']: x for x in scenes['learned']}
        for x in scenes['census']:
            y = learned.get(x['id'])
            other = f'{y["epe"]:.3f} / {y["d1"]:.2f}' if y else '–'
            print(f'| {x["id"]} | {x["epe"]:.3f} / {x["d1"]:.2f} | {other} |')


if __name__ == '__main__':
    main()
