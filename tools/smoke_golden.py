#!/usr/bin/env python
"""The deterministic numbers of a smoke run, pinned: `tests/golden/smoke_<profile>.json`.

`values(run_dir)` reads what a finished smoke chain wrote (the sequences, every checkpoint's training, the corrective
rollouts' account, every evaluated run, MIA's execution-state check, the module training and gate tables, E-SPA's
boundary errors) and gives each number at the precision the tables print it; `world` holds what is the same on every
CPU (the generated episodes, the expert paths, the true step boundaries, hashed). The tests compare a fresh run's values with the committed file by equality (tests/test_recurrent_smoke.py);
changing one is a reviewed diff of that file, written by

    python tools/smoke_golden.py --profile smoke_recurrent      # after `pytest tests/test_recurrent_smoke.py` made the run

which prints what changed (`--profile smoke` after `pytest tests/test_paper_notebooks.py`, for the Qwen2.5-VL backbone). The runs are deterministic on one machine (same CPU kind, same thread counts); across CPU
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
    import pandas as pd
    out = {'sequences': {}, 'training': {}, 'rollouts': {}, 'evaluation': {}, 'recovering_detection': {}}
    for f in sorted((run / 'sequences').glob('*.npz')):
        s = load_sequences(f)
        out['sequences'][f.stem] = {'sequences': len(s), 'states': s.n_states, 'targets': s.targets()}
    for d in sorted((run / 'models').iterdir()):
        h = d / 'history.json'
        if not h.exists(): continue
        h = json.loads(h.read_text())
        last = (h.get('history') or [{}])[-1].get('loss')
        out['training'][d.name] = {'steps': h.get('steps'), 'samples': h.get('samples'), 'final_loss': None if last is None else round(last, 4),
                                   **({'rounds': [{k: (round(v, 1) if isinstance(v, float) else v) for k, v in r.items() if k in ('episodes', 'SR', 'samples')}
                                                  for r in h['on_policy']['rounds']]} if h.get('on_policy') else {})}
    acc = run / 'rollouts' / 'supervision_account.json'
    if acc.exists():
        a = json.loads(acc.read_text())
        out['rollouts'] = {k: a.get(k) for k in ('records', 'episodes', 'passes', 'episodes_completed', 'segments', 'segments_accepted_at_attempt',
                                             'interventions', 'interventions_completed', 'trajectory_states', 'recovering_states', 'D_S', 'D_A', 'DAgger')}
    for f in sorted((run / 'eval').glob('*.jsonl')):
        recs = [r for r in read_records(f) if 'SR' in r]
        if not recs: continue
        g = aggregate(recs, ('NE', 'SR', 'SPL', 'nDTW'))
        out['evaluation'][f.stem] = {'episodes': g['episodes'], **{k: round(g[k], 1) for k in ('NE', 'SR', 'SPL', 'nDTW')},
                                     'steps': sum(r['steps'] for r in recs)}
    tables = run / 'results' / 'tables'
    csv = lambda name: pd.read_csv(tables / f'{name}.csv') if (tables / f'{name}.csv').exists() else None
    r3 = lambda v: None if v != v else round(float(v), 3)                              # NaN: None
    if (t := csv('module_training')) is not None:
        out['module_training'] = {r.module: {'value': r3(r.value), 'baseline': r3(r['baseline value']), 'queries': int(r.queries)} for _, r in t.iterrows()}
    if (t := csv('module_gates')) is not None:
        out['module_gates'] = {r.gate: {'measured': r3(r.measured), 'holds': None if r.holds != r.holds else bool(r.holds)} for _, r in t.iterrows()}
    if (t := csv('espa_alignment')) is not None:
        out['espa_alignment'] = {f'{r.data} / {r.method}': {'boundaries': int(r.boundaries), 'boundary_error_frames': r3(r.boundary_error_frames),
                                                             'within_2_frames': r3(r.within_2_frames)}
                                 for _, r in t.iterrows() if str(r.data).startswith('embedded')}   # the real files' rows: tests/test_conformance.py
    out['world'] = world_values(run / 'world')
    det = run / 'eval' / 'recovering_detection.json'
    if det.exists():
        out['recovering_detection'] = {k: {m: (round(v[m], 1) if isinstance(v[m], float) and v[m] == v[m] else v[m]) for m in ('states', 'recovering', 'said_recovering', 'recall')}
                                       for k, v in json.loads(det.read_text()).items()}
    return out


def world_values(world: Path) -> dict:
    """What holds across CPUs: the generated world (each split's episodes and their sha256 over the instructions, starts and
    goals), the expert paths (actions and the positions rounded to the millimetre, hashed) and the true step boundaries."""
    import hashlib
    from route2step.data import load_split
    from route2step.world.worlds import read_steps
    out = {}
    for d in sorted((world / 'datasets').glob('*/*')):
        ep, gt, steps = d / f'{d.name}.json.gz', d / f'{d.name}_gt.json.gz', d / f'{d.name}_steps.json'
        if not ep.exists(): continue
        sp = load_split(ep, gt if gt.exists() else None)
        h_ep, h_path = hashlib.sha256(), hashlib.sha256()
        for e in sp.episodes:
            h_ep.update(json.dumps([e.episode_id, e.scene_id, e.instruction_text, [round(float(x), 3) for x in e.start_position],
                                    [round(float(x), 3) for x in e.goal_position]]).encode())
            tr = sp.trajectories.get(e.episode_id) if sp.trajectories else None
            if tr is not None:
                h_path.update(json.dumps([list(map(int, tr.actions)), [[round(float(x), 3) for x in p] for p in tr.positions]]).encode())
        v = {'episodes': len(sp.episodes), 'episodes_sha256': h_ep.hexdigest()[:16]}
        if sp.trajectories: v['expert_paths_sha256'] = h_path.hexdigest()[:16]
        if steps.exists():
            al = read_steps(steps)
            v['step_boundaries_sha256'] = hashlib.sha256(json.dumps({k: [list(a.sub_instructions), list(map(int, a.boundaries))]
                                                                     for k, a in sorted(al.items())}).encode()).hexdigest()[:16]
        out[f'{d.parent.name}/{d.name}'] = v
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
    if not (run / 'models').exists(): sys.exit(f"{run}: no smoke run here (run `pytest tests/test_recurrent_smoke.py` or `route2step reproduce --profile {args.profile}` first)")
    new = values(run)
    dest = ROOT / 'tests' / 'golden' / f'smoke_{args.profile}.json'
    old = json.loads(dest.read_text()) if dest.exists() else {}
    changed = diff(old, new)
    dest.write_text(json.dumps(new, indent=1, sort_keys=True) + '\n')
    print(f"{dest.relative_to(ROOT)}: {len(changed)} value(s) changed" + ''.join(f'\n  {c}' for c in changed[:60]))
