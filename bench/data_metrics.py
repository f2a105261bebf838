"""Benchmark of the data and metrics layers: reading + rebuilding R2R-CE val_unseen, per-episode metrics,
and record-store appends. Writes results/bench/data_metrics.json. Run: make bench (or python bench/data_metrics.py)."""
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from route2step.data import load_split
from route2step.metrics import dtw_distance, episode_metrics
from route2step.results import RecordStore
from route2step.provenance import find_repo_root, write_bench

ROOT = find_repo_root(Path(__file__).parent)
SHARED = Path(os.environ.get('ROUTE2STEP_CONFORMANCE_DATA') or ROOT.parent / 'shared' / 'data')


def best_of(fn, repeat=5):
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter(); fn(); ts.append(time.perf_counter() - t0)
    return min(ts)


figures, notes = {}, []
ep_file = SHARED / 'r2r_vlnce/val_unseen/val_unseen.json.gz'
if ep_file.exists():
    split = None
    def load():
        global split
        split = load_split(ep_file, SHARED / 'r2r_vlnce/val_unseen/val_unseen_gt.json.gz')
    t = best_of(load, 3)
    figures['r2r_val_unseen_load_s'] = t
    figures['r2r_val_unseen_episodes_per_s'] = len(split.episodes) / t
    # metrics of every gt trajectory scored as if it were an agent run (geodesic ~ Euclidean to the goal here)
    eps = split.episodes.by_id()
    def score():
        for eid, tr in split.trajectories.items():
            e = eps[eid]
            d = np.linalg.norm(tr.positions - e.goal_position, axis=1)
            episode_metrics(tr.positions, d, True, e.geodesic_distance, e.reference_path)
    t = best_of(score, 3)
    figures['episode_metrics_ms'] = 1000 * t / len(split.trajectories)
else:
    notes.append(f'R2R-CE conformance files not found at {SHARED}: split timings skipped')

rng = np.random.default_rng(0)
q, r = np.cumsum(rng.normal(size=(500, 3)), 0), np.cumsum(rng.normal(size=(100, 3)), 0)
figures['dtw_500x100_ms'] = 1000 * best_of(lambda: dtw_distance(q, r), 10)

with tempfile.TemporaryDirectory() as d:
    st = RecordStore(Path(d) / 'r.jsonl')
    rec = {'NE': 1.0, 'SR': 1.0, 'positions': np.zeros((100, 3))}
    n = 300
    t0 = time.perf_counter()
    for i in range(n): st.append({'episode_id': str(i), **rec})
    figures['record_appends_per_s'] = n / (time.perf_counter() - t0)

path = write_bench('data_metrics', figures, goals={'episode_metrics_ms': 'well under the env step cost (informative)'},
                   notes='; '.join(notes) or None)
print(path)
for k, v in figures.items(): print(f'  {k}: {v:.3f}')
