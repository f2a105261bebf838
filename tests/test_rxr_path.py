"""The RxR path end to end on the embedded world's RxR-CE-format split, through the profile machinery the paper profile
uses (`sources` with dataset='rxr', `correction.evaluate_variant`, `route2step perturb --dataset rxr`): the English guide
episodes are loaded, Landmark-RxR-format sub-paths are mapped onto their trajectories, and agents are evaluated on a
couple of episodes with the same runner and metrics as R2R."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

pytest.importorskip('panda3d'); pytest.importorskip('trimesh')
from route2step.core import STOP
from route2step.data import RXR_ENGLISH, read_episodes
from route2step.navigation.evaluate import ForwardAgent, evaluate
from route2step.pipeline.profile import load_profile
from route2step.pipeline.sources import (env_factory, load_profile_split, probe_queries_path, probe_truth_counts, profile_datasets, split_files)
from route2step.world.worlds import build_world, read_steps

EXE = str(Path(sys.executable).with_name('route2step'))


@pytest.fixture(scope='module')
def prof(tmp_path_factory):
    d = tmp_path_factory.mktemp('rxr')
    build_world(d / 'w', 'smoke', seed=0, progress=False)
    cfg = {'profile': 'rxr_test', 'run_dir': str(d / 'run'), 'results_dir': str(d / 'results'), 'world': {'out': str(d / 'w')},
           'dataset_roots': [str(d / 'w' / 'datasets')], 'datasets': ['r2r', 'rxr'], 'sensor': {'width': 32, 'height': 24},
           'sft': {'alignment': 'ground-truth', 'frame_width': 32, 'frame_height': 24},
           'variants': {'eval_episodes': 2, 'max_steps': 200, 'workers': 1}}
    p = d / 'rxr_test.yaml'
    p.write_text(yaml.safe_dump(cfg))
    return d, load_profile(p)                      # the checked profile the modules read their settings from


class TrajectoryReplay:
    "Replays each episode's reference trajectory in the 15-degree action space (what load_profile_split rebuilt)."
    def __init__(self, trajectories): self.trajectories, self.decisions = trajectories, []
    def reset(self, instruction, episode=None): self.queue = [int(a) for a in self.trajectories[episode.episode_id].actions]
    def act(self, frame): return self.queue.pop(0) if self.queue else STOP


def test_the_profile_loads_and_maps_the_english_guide_episodes(prof):
    d, cfg = prof
    assert profile_datasets(cfg) == ['r2r', 'rxr']
    every = read_episodes(split_files(d, cfg, 'val_unseen', 'rxr')[0])
    sp = load_profile_split(d, cfg, 'val_unseen', 'rxr')
    english = [e.episode_id for e in every if e.language in RXR_ENGLISH]
    assert [e.episode_id for e in sp.episodes] == english and 0 < len(english) < len(every)
    assert sorted(sp.trajectories) == sorted(english) and sp.missing_gt == []
    truth, counts = probe_truth_counts(d, cfg, 'val_unseen', 'rxr')
    assert counts['source'] == 'Landmark-RxR mapped' and counts['mapped'] == len(english) == len(truth)
    steps = read_steps(d / 'w/datasets/R2R_embedded/val_unseen/val_unseen_steps.json')
    for k, al in truth.items():                    # the mapped steps are the world's true ones, ending on the last frame
        assert al.sub_instructions == steps[k].sub_instructions and al.boundaries[-1] == sp.trajectories[k].T


def test_the_gt_trajectory_scores_as_itself_and_a_walker_through_evaluate_variant(prof, monkeypatch):
    d, cfg = prof
    sp = load_profile_split(d, cfg, 'val_unseen', 'rxr')
    eps = sp.episodes.episodes[:2]
    make_env = env_factory(d, cfg, render=False)
    recs = evaluate(make_env, lambda: TrajectoryReplay(sp.trajectories), eps, d / 'replay.jsonl', shard=(0, 1), progress=False)
    assert [r['episode_id'] for r in recs] == [e.episode_id for e in eps]
    for r in recs:
        assert r['SR'] == 1.0 and r['NE'] < 0.5 and r['nDTW'] == pytest.approx(1.0) and r['SPL'] > 0.5
    # the variants' evaluation over the RxR split: the same runner, records under eval/rxr/ (a walker for the checkpoint)
    import route2step.navigation.variants as variants
    from route2step.pipeline import correction
    monkeypatch.setattr(correction, 'make_variant_agent', lambda *a, **k: ForwardAgent())
    out = correction.evaluate_variant(d, cfg, 'level_separated', dataset='rxr', workers=1, progress=False)
    assert [r['episode_id'] for r in out] == [e.episode_id for e in variants.pick_episodes(sp.episodes, 2)]
    plain = evaluate(make_env, ForwardAgent, variants.pick_episodes(sp.episodes, 2), d / 'walker.jsonl', shard=(0, 1), progress=False)
    keys = ('episode_id', 'SR', 'NE', 'SPL', 'nDTW')                   # the same walker evaluated directly: the same outcomes
    assert [{k: r[k] for k in keys} for r in out] == [{k: r[k] for k in keys} for r in plain]
    lines = (d / 'run/eval/rxr/level_separated.jsonl').read_text().splitlines()
    assert [json.loads(l)['episode_id'] for l in lines] == [r['episode_id'] for r in out]
    assert not (d / 'run/eval/level_separated.jsonl').exists()


def test_perturb_writes_the_rxr_off_path_queries(prof):
    d, cfg = prof
    r = subprocess.run([EXE, 'perturb', '--profile', cfg['_path'], '--dataset', 'rxr', '--limit', '1', '--quiet'],
                       capture_output=True, text=True, cwd=d)
    assert r.returncode == 0, r.stderr[-2000:]
    q = probe_queries_path(d, cfg, 'val_unseen', 'rxr')
    assert q == d / 'run/probe/rxr_val_unseen_offpath.jsonl' and str(q) in r.stdout
    first = load_profile_split(d, cfg, 'val_unseen', 'rxr').episodes[0].episode_id
    ids = {json.loads(l)['episode_id'] for l in q.read_text().splitlines() if l.strip()}
    assert ids == {first}                         # --limit 1: the first English guide episode


def test_the_released_protocol_on_rxr_keeps_the_english_episodes_and_says_so(prof, monkeypatch):
    """The released checkpoints' evaluation of an RxR-format split in three languages (the world tags its guide episodes
    en-US, en-IN, hi-IN in turn) under the official RxR script's defaults: the English episodes only, MIA's
    re-segmentation on, and `released.protocol.json` beside the records says what ran (a walker for the checkpoints)."""
    import route2step.navigation.variants as variants
    from route2step.pipeline import correction
    asked = []
    monkeypatch.setattr(correction, 'released_models_dir', lambda root, cfg: prof[0] / 'models')
    monkeypatch.setattr(correction, 'make_released_agent', lambda *a, **k: asked.append(k) or ForwardAgent())
    d, cfg = prof
    every = read_episodes(split_files(d, cfg, 'val_unseen', 'rxr')[0])
    assert sorted({e.language for e in every}) == ['en-IN', 'en-US', 'hi-IN']
    out = correction.evaluate_variant(d, cfg, 'released', dataset='rxr', workers=1, progress=False)
    english = [e.episode_id for e in every if e.language in RXR_ENGLISH]
    kept = variants.pick_episodes(load_profile_split(d, cfg, 'val_unseen', 'rxr').episodes, 2)
    assert [r['episode_id'] for r in out] == [e.episode_id for e in kept] and set(r['episode_id'] for r in out) <= set(english)
    # SPL's shortest path: the dataset's where the episode has one (the embedded world's own geodesic), else the simulator's
    assert [r['shortest_path'] for r in out] == ['dataset' if e.geodesic_distance is not None else 'simulator' for e in kept]
    assert asked and all(k['mia_resegmentation'] is True for k in asked)          # the RxR protocol's MIA
    rec = json.loads((d / 'run/eval/rxr/released.protocol.json').read_text())
    count = lambda langs: {l: sum(e.language == l for e in every) for l in langs}
    assert rec['languages_in_split'] == count(['en-IN', 'en-US', 'hi-IN']) and rec['languages_kept'] == count(['en-IN', 'en-US'])
    assert (rec['options']['english_only'], rec['options']['mia_resegmentation'], rec['episodes_evaluated']) == (True, True, 2)
    # R2R under the same profile: the R2R script's defaults (no re-segmentation), records where they always were
    asked.clear()
    correction.evaluate_variant(d, cfg, 'released', workers=1, progress=False)
    assert all(k['mia_resegmentation'] is False for k in asked) and (d / 'run/eval/released.jsonl').exists()
    assert json.loads((d / 'run/eval/released.protocol.json').read_text())['options']['english_only'] is False
