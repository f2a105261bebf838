"""The paper profile's chain without an embedded world: R2R-CE-layout data under a data root, `simulator: habitat`,
E-SPA alignments of the train split, then training, corrective rollouts, correction checkpoints, evaluation and
transfer, all through `route2step reproduce`. habitat-sim is the test stand-in of tests/habitat_stub (the embedded
world's grid and renderer behind habitat-sim's API; it checks the chain and the adapter, not habitat-sim, whose API shape
tests/test_habitat_api.py checks against v0.2.4's source), and the episodes are the smoke world's copied into R2R-CE's
folders. Before anything starts, a profile that lacks a piece names every missing piece."""
import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

pytest.importorskip('torch'); pytest.importorskip('transformers'); pytest.importorskip('panda3d'); pytest.importorskip('papermill')
REPO = Path(__file__).resolve().parent.parent
EXE = str(Path(sys.executable).with_name('route2step'))
STUB = REPO / 'tests' / 'habitat_stub'
NAME = 'paper_like_test'
# the paper notebooks that run on real data (the others need an embedded world and are skipped for such a profile)
NOTEBOOKS = ['training_configuration', 'main_results', 'level_separation', 'paired_recovery_routing', 'execution_trace',
             'semantic_progress_robustness', 'cross_policy_transfer']


def run(*args, stub=True):
    env = {**os.environ}
    if stub: env['PYTHONPATH'] = os.pathsep.join([str(STUB)] + [p for p in [env.get('PYTHONPATH')] if p])
    else: env.pop('PYTHONPATH', None)
    return subprocess.run([EXE, *args], cwd=REPO, capture_output=True, text=True, env=env)


@pytest.fixture(scope='module')
def paper_like(tmp_path_factory):
    assert run('world', '--profile', 'smoke', '--quiet').returncode == 0
    world = REPO / 'runs' / 'smoke' / 'world'
    d = tmp_path_factory.mktemp('paper_like')
    data = d / 'data'
    for split in ('train', 'val_unseen'):
        for sub, name in (('R2R_VLNCE_v1-3', f'{split}.json.gz'), ('R2R_VLNCE_v1-3_preprocessed', f'{split}_gt.json.gz')):
            (data / 'datasets' / sub / split).mkdir(parents=True)
            shutil.copy(world / 'datasets' / 'R2R_embedded' / split / name, data / 'datasets' / sub / split / name)
    shutil.copytree(world / 'scene_datasets', data / 'scene_datasets')
    (data / 'datasets' / 'FGR2R').mkdir()                        # the probe's human steps, in FG-R2R's format
    shutil.copy(world / 'datasets' / 'FGR2R_embedded' / 'FGR2R_val_unseen.json', data / 'datasets' / 'FGR2R' / 'FGR2R_val_unseen.json')
    smoke = yaml.safe_load((REPO / 'configs' / 'smoke.yaml').read_text())
    sft = {**smoke['sft'], 'alignment': 'espa'}
    for k in ('tower', 'near_goal', 'off_path', 'noisy_expert'): sft.pop(k, None)   # embedded-world options: the pretrained tower, grid poses
    cfg = {'profile': NAME, 'results_dir': str(d / 'results'), 'run_dir': str(d / 'run'), 'data_root': str(data),
           'dataset_roots': [str(data / 'datasets')], 'simulator': 'habitat', 'sensor': {'width': 64, 'height': 48, 'hfov_deg': 79},
           'max_episode_steps': 500, 'espa': {'encoder': {'kind': 'none'}}, 'sft': sft,
           'variants': {**smoke['variants'], 'names': ['expert_path', 'level_separated', 'fixed_normal', 'unified'], 'eval_episodes': 2, 'max_steps': 15},
           'notebooks': smoke['notebooks']}
    p = d / f'{NAME}.yaml'
    p.write_text(yaml.safe_dump(cfg))
    yield d, p
    shutil.rmtree(REPO / 'runs' / NAME, ignore_errors=True)


def test_a_profile_missing_pieces_names_them_all_before_starting(paper_like):
    d, p = paper_like
    cfg = yaml.safe_load(p.read_text())
    cfg['dataset_roots'], cfg['results_dir'] = [str(d / 'nowhere')], str(d / 'results_bad')
    bad = d / 'bad.yaml'; bad.write_text(yaml.safe_dump(cfg))
    r = run('reproduce', '--profile', str(bad), '--notebook', 'training_configuration', stub=False)
    assert r.returncode == 2, r.stdout + r.stderr
    assert 'the real-data chain cannot start' in r.stderr and 'habitat-sim is not installed' in r.stderr
    assert "no R2R-CE 'train' split" in r.stderr and "no R2R-CE 'val_unseen' split" in r.stderr and str(d / 'nowhere') in r.stderr
    assert not (d / 'run').exists()                                # nothing was started
    # the notebooks alone still run (here the settings table, which reads only the profile)
    r = run('reproduce', '--profile', str(bad), '--notebook', 'training_configuration', '--no-stages', stub=False)
    assert r.returncode == 0, r.stderr[-2000:]
    assert (d / 'results_bad' / 'tables' / 'training_configuration.csv').exists() and not (d / 'run' / 'models').exists()


def test_the_paper_chain_runs_on_r2r_ce_layout_through_habitat(paper_like):
    d, p = paper_like
    r = run('reproduce', '--profile', str(p), '--notebook', *NOTEBOOKS, '--lanes', '1')
    assert r.returncode == 0, r.stdout[-3000:] + r.stderr[-3000:]
    run_dir = d / 'run'
    al = [json.loads(l) for l in (run_dir / 'espa' / 'train_normalized.jsonl').read_text().splitlines() if l.strip()]
    train = json.loads(__import__('gzip').open(d / 'data/datasets/R2R_VLNCE_v1-3/train/train.json.gz').read())['episodes']
    assert len([a for a in al if 'boundaries' in a]) == len(train)        # E-SPA aligned every train episode
    for m in ('mia', 'mag', 'unified', 'mia+S', 'mag+A', 'unified+SG'):
        assert (run_dir / 'models' / m / 'final' / 'config.json').exists(), m
    h = json.loads((run_dir / 'models' / 'mag' / 'history.json').read_text())
    assert 'train' in h and 'alignments' in h and 'world_generator' not in h   # keyed by the R2R-CE files, not a world
    acc = json.loads((run_dir / 'rollouts' / 'supervision_account.json').read_text())
    assert acc['episodes'] == 2 and acc['segments'] > 0
    assert (run_dir / 'espa' / 'val_unseen_normalized.jsonl').exists()         # the execution trace's reference steps
    for v in ('expert_path', 'level_separated', 'fixed_normal', 'unified'):
        recs = [json.loads(l) for l in (run_dir / 'eval' / f'{v}.jsonl').read_text().splitlines() if l.strip()]
        assert len(recs) == 2 and all(0 < len(x['actions']) <= 15 for x in recs), v
    assert (run_dir / 'eval' / 'transfer_unified_mia.jsonl').exists()
    assert (d / 'results' / 'tables' / 'training_configuration.csv').exists()
    import pandas as pd
    main = pd.read_csv(d / 'results' / 'tables' / 'main_results.csv')      # the evaluation records, tabulated
    assert len(main) == 3 and set(main['SR']) <= set(range(0, 101))
    assert len(pd.read_csv(d / 'results' / 'tables' / 'cross_policy_transfer.csv')) >= 4
    assert (run_dir / 'probe' / 'val_unseen_offpath.jsonl').stat().st_size > 0     # off-path queries in the habitat env
    mia = pd.read_csv(d / 'results' / 'tables' / 'semantic_progress_robustness.csv')
    assert len(mia) == 3 and (mia['deviated queries'] > 0).all() and (mia['on-path queries'] > 0).all()
    alloc = pd.read_csv(d / 'results' / 'tables' / 'correction_allocation.csv')
    assert set(alloc['variant']) == {'expert_path', 'level_separated'}
    for f in ('level_separation', 'corrective_rollout', 'recovery_routing_cases', 'execution_trace'):
        assert (d / 'results' / 'figures' / f'{f}.png').exists(), f
    # a second run finds every stage done
    r2 = run('reproduce', '--profile', str(p), '--notebook', *NOTEBOOKS, '--lanes', '1')
    assert r2.returncode == 0 and 'cached' in r2.stdout
