#!/usr/bin/env python3
"""scripts/train_matching_cost.py on rendered scenes (`tristereo synth`, shapes in front of a
wall): a short run lowers the loss, and on the held-out scenes its features find the true
shift (winner takes all, within 1 px) more often than census does on the same pixels; the file
it writes is one `tristereo infer --cost learned --cost-model` runs.
  matching_cost_training_check.py SOURCE_DIR TOOL"""
import json
import os
import subprocess
import sys
import tempfile

source, tool = sys.argv[1], sys.argv[2]
with tempfile.TemporaryDirectory() as d:
    scenes = os.path.join(d, 'scenes')
    subprocess.run([tool, 'synth', '--out', scenes, '--count', '8', '--height', '96', '--width',
                    '192', '--family', 'objects', '--seed', '5', '--split', '0.75',
                    '--no-preview'], check=True, capture_output=True)
    model = os.path.join(d, 'cost.json')
    env = dict(os.environ, RENDERED=scenes, STEPS='300', THREADS='1', SEED='0')
    run = subprocess.run(['/usr/bin/python3', os.path.join(source, 'scripts',
                                                           'train_matching_cost.py'), model],
                         env=env, capture_output=True, text=True)
    print(run.stdout[-2000:], run.stderr[-2000:])
    if run.returncode != 0:
        sys.exit('training failed')
    t = json.load(open(model))['training']
    failures = []
    if not t['loss'] < 0.8 * t['first_loss']:
        failures.append(f'the loss did not fall: {t["first_loss"]:.4f} -> {t["loss"]:.4f}')
    if not t['held_out_row_accuracy'] > t['held_out_census_row_accuracy'] + 0.02:
        failures.append(f'held-out accuracy {t["held_out_row_accuracy"]:.4f} not above '
                        f'census\'s {t["held_out_census_row_accuracy"]:.4f}')
    first = open(os.path.join(scenes, 'test.txt')).readline().split()
    out = os.path.join(d, 'infer')
    infer = subprocess.run([tool, 'infer', '--method', 'tri-sgm', '--cost', 'learned',
                            '--cost-model', model, '--maxdisp', '32', '--left',
                            os.path.join(scenes, first[0]), '--middle',
                            os.path.join(scenes, first[1]), '--right',
                            os.path.join(scenes, first[2]), '--out', out],
                           capture_output=True, text=True)
    if infer.returncode != 0 or not os.path.exists(os.path.join(out, 'disparity.pfm')):
        failures.append('infer --cost-model did not run the trained file: ' + infer.stderr[-500:])
    if failures:
        sys.exit('\n'.join(failures))
    print('ok')
