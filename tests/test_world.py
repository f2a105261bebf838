"""The embedded world from the command line: `route2step world` writes R2R-CE-format splits that the foundation's
readers load, whose gt replays exactly in the embedded Env, and that `route2step stats` describes."""
import json
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip('panda3d'); pytest.importorskip('trimesh')
from route2step.data import load_split, read_fgr2r, join_annotations
from route2step.world.embedded import EmbeddedEnv
from route2step.world.worlds import read_steps, SPLITS

EXE = str(Path(sys.executable).with_name('route2step'))


@pytest.fixture(scope='module')
def world(tmp_path_factory):
    out = tmp_path_factory.mktemp('world')
    r = subprocess.run([EXE, 'world', '--preset', 'smoke', '--seed', '5', '--out', str(out), '--quiet'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert 'val_unseen' in r.stdout
    return out


def test_splits_load_and_replay_exactly(world):
    env = EmbeddedEnv(world / 'scene_datasets', width=32, height=24)
    for split in SPLITS:
        d = world / 'datasets' / 'R2R_embedded' / split
        sp = load_split(d / f'{split}.json.gz')
        steps = read_steps(d / f'{split}_steps.json')
        assert sp.missing_gt == [] and len(sp.episodes) == len(steps) > 0
        for ep in sp.episodes:
            gt, al = sp.gt[ep.episode_id], steps[ep.episode_id]
            al.check_trajectory(sp.trajectories[ep.episode_id])
            obs, info = env.reset(options={'episode': ep})
            assert obs.rgb.shape == (24, 32, 3)
            for a in gt.actions[:-1]:
                obs, _, term, trunc, info = env.step(a)
                assert not (term or trunc)
            assert np.array_equal(obs.pose.position, gt.locations[-1])          # the gt replays bit for bit
            assert info['distance_to_goal'] < 0.5
        fg = read_fgr2r(world / 'datasets' / 'FGR2R_embedded' / f'FGR2R_{split}.json')
        assert len(join_annotations(sp.episodes, fg).joined) == len(sp.episodes)
    env.close()


def test_stats_describes_the_world(world):
    r = subprocess.run([EXE, 'stats', '--roots', str(world / 'datasets'), '--json'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    rows = {(row['dataset'], row['split']): row for row in json.loads(r.stdout)}
    assert set(rows) == {('R2R_embedded', s) for s in SPLITS} | {('RxR_embedded', f'{s}_guide') for s in SPLITS}
    for (dataset, split), row in rows.items():
        assert row['episodes'] == row['gt_trajectories'] > 0
        if dataset == 'R2R_embedded': assert row['annotation'] == 'fgr2r' and row['annotated'] == row['episodes']
        else:                         # Landmark-RxR annotates the English guide instructions only (2 of every 3 here)
            from route2step.data import read_episodes, RXR_ENGLISH
            eps = read_episodes(world / 'datasets' / dataset / split.removesuffix('_guide') / f'{split}.json.gz')
            assert row['annotation'] == 'landmark_rxr' and row['annotated'] == sum(e.language in RXR_ENGLISH for e in eps) < row['episodes']


def test_a_second_build_is_a_no_op(world):
    before = {p: p.stat().st_mtime_ns for p in world.rglob('*.json.gz')}
    r = subprocess.run([EXE, 'world', '--preset', 'smoke', '--seed', '5', '--out', str(world), '--quiet'], capture_output=True, text=True)
    assert r.returncode == 0
    assert before == {p: p.stat().st_mtime_ns for p in world.rglob('*.json.gz')}


def test_the_smoke_world_is_the_pinned_one_on_every_cpu(tmp_path):
    """What holds across machines, unlike trained numbers: the smoke world (preset smoke, seed 0) built anew gives the
    episodes, expert paths and true step boundaries pinned in tests/golden/smoke_smoke.json (`world`; hashed to the
    millimetre by tools/smoke_golden.py)."""
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / 'tools'))
    from smoke_golden import world_values, diff
    r = subprocess.run([EXE, 'world', '--preset', 'smoke', '--seed', '0', '--out', str(tmp_path / 'w'), '--quiet'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    pinned = json.loads((Path(__file__).resolve().parent / 'golden' / 'smoke_smoke.json').read_text())['world']
    changed = diff(pinned, world_values(tmp_path / 'w'))
    assert not changed, "the smoke world differs from tests/golden/smoke_smoke.json:\n  " + "\n  ".join(changed)
