#!/usr/bin/env python
"""The deterministic numbers of a smoke run, pinned: `tests/golden/smoke_<profile>.json`.

`values(run_dir)` reads what a finished smoke chain wrote (the sequences, every checkpoint's training, the corrective
rollouts' account, every evaluated run, MIA's execution-state check) and gives each number at the precision the tables
print it. The tests compare a fresh run's values with the committed file by equality (tests/test_recurrent_smoke.py);
changing one is a reviewed diff of that file, written by

    python tools/smoke_golden.py --profile smoke_recurrent      # after `pytest tests/test_recurrent_smoke.py` made the run

which prints what changed. The runs are deterministic on one machine (same CPU kind, same thread counts); across CPU
kinds floating-point sums may differ in their last bits, and so may a trained model's choices.
"""
import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def values(run: Path) -> dict:
    "Every deterministic number of the smoke run in `run` (see above)."
    sys.path.insert(0, str(ROOT))
    from route2step.modules.recurrent import load_sequences
    from route2step.results import read_records
    from route2step.metrics import aggregate
    out = {'sequences': {}, 'training': {}, 'rollouts': {}, 'evaluation': {}, 'recovering_detection': {}}
    for f in sorted((run / 'sequences').glob('*.npz')):
        s = load_sequences(f)
        out['sequences'][f.stem] = {'sequences': len(s), 'states': s.n_states, 'targets': s.targets()}
    for d in sorted((run / 'models').iterdir()):
        h = d / 'history.json'
        if not h.exists(): continue
        h = json.loads(h.read_text())
        out['training'][d.name] = {'steps': h.get('steps'), 'samples': h.get('samples'), 'final_loss': round(h['history'][-1]['loss'], 4),
                                   **({'rounds': [{k: (round(v, 1) if isinstance(v, float) else v) for k, v in r.items() if k in ('episodes', 'SR', 'samples')}
                                                  for r in h['on_policy']['rounds']]} if h.get('on_policy') else {})}
    acc = run / 'rollouts' / 'supervision_account.json'
    if acc.exists():
        a = json.loads(acc.read_text())
        out['rollouts'] = {k: a[k] for k in ('records', 'episodes', 'passes', 'episodes_completed', 'segments', 'segments_accepted_at_attempt',
                                             'interventions', 'interventions_completed', 'trajectory_states', 'recovering_states', 'D_S', 'D_A', 'DAgger')}
    for f in sorted((run / 'eval').glob('*.jsonl')):
        recs = [r for r in read_records(f) if 'SR' in r]
        if not recs: continue
        g = aggregate(recs, ('NE', 'SR', 'SPL', 'nDTW'))
        out['evaluation'][f.stem] = {'episodes': g['episodes'], **{k: round(g[k], 1) for k in ('NE', 'SR', 'SPL', 'nDTW')},
                                     'steps': sum(r['steps'] for r in recs)}
    det = run / 'eval' / 'recovering_detection.json'
    if det.exists():
        out['recovering_detection'] = {k: {m: (round(v[m], 1) if isinstance(v[m], float) and v[m] == v[m] else v[m]) for m in ('states', 'recovering', 'said_recovering', 'recall')}
                                       for k, v in json.loads(det.read_text()).items()}
    return out


def diff(a, b, path='') -> list[str]:
    "Where two value trees differ, as 'path: old -> new' lines."
    if isinstance(a, dict) and isinstance(b, dict):
        return [x for k in sorted(set(a) | set(b)) for x in diff(a.get(k), b.get(k), f'{path}.{k}' if path else str(k))]
    return [] if a == b else [f'{path}: {a!r} -> {b!r}']


if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--profile', default='smoke_recurrent')
    args = ap.parse_args()
    run = ROOT / 'runs' / args.profile
    if not (run / 'models').exists(): sys.exit(f"{run}: no smoke run here (run `pytest tests/test_recurrent_smoke.py` first)")
    new = values(run)
    dest = ROOT / 'tests' / 'golden' / f'smoke_{args.profile}.json'
    old = json.loads(dest.read_text()) if dest.exists() else {}
    changed = diff(old, new)
    dest.write_text(json.dumps(new, indent=1, sort_keys=True) + '\n')
    print(f"{dest.relative_to(ROOT)}: {len(changed)} value(s) changed" + ''.join(f'\n  {c}' for c in changed[:60]))
