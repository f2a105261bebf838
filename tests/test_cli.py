"""The installed `route2step` console script, as a user runs it."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from route2step.results import RecordStore

EXE = str(Path(sys.executable).with_name('route2step'))


def run(*args, cwd=None, env=None):
    return subprocess.run([EXE, *args], capture_output=True, text=True, cwd=cwd, env={**os.environ, **(env or {})})


def test_help_lists_every_stage():
    r = run('--help')
    assert r.returncode == 0
    for cmd in ('stats', 'metrics', 'data', 'reproduce', 'rollouts', 'variants', 'evaluate', 'video', 'report'):
        assert cmd in r.stdout
    for sub in (('stats', '--help'), ('metrics', '--help'), ('data', 'check', '--help'), ('reproduce', '--help'), ('video', '--help'),
                ('report', '--help')):
        r = run(*sub)
        assert r.returncode == 0 and 'usage: route2step' in r.stdout


def test_version():
    from route2step import __version__
    assert run('--version').stdout.strip() == f'route2step {__version__}'


def test_stats_of_the_real_r2r_ce_split(shared_data):
    r = run('stats', str(shared_data / 'r2r_vlnce/val_unseen/val_unseen.json.gz'),
            '--annotations', str(shared_data / 'fgr2r/FGR2R_val_unseen.json'), '--json')
    assert r.returncode == 0, r.stderr
    row, = json.loads(r.stdout)
    assert (row['episodes'], row['scenes'], row['gt_trajectories'], row['annotated']) == (1839, 11, 1839, 1839)


def test_stats_bad_input_names_the_file(tmp_path):
    bad = tmp_path / 'val.json.gz'
    bad.write_bytes(b'not gzip')
    r = run('stats', str(bad))
    assert r.returncode == 2 and 'val.json.gz' in r.stderr and 'cannot be read' in r.stderr


def test_metrics_excludes_unreachable_and_reports_ci(tmp_path):
    st = RecordStore(tmp_path / 'run.jsonl')
    for i in range(10):
        st.append({'episode_id': str(i), 'NE': float(i), 'OS': 1.0, 'SR': float(i < 5), 'SPL': 0.5 * (i < 5),
                   'nDTW': 0.5, 'SDTW': 0.5 * (i < 5), 'excluded': False})
    st.append({'episode_id': 'x', 'NE': float('inf'), 'OS': float('nan'), 'SR': float('nan'), 'SPL': float('nan'),
               'nDTW': float('nan'), 'SDTW': float('nan'), 'excluded': True})
    r = run('metrics', str(st.path), '--ci', '--json')
    assert r.returncode == 0, r.stderr
    row, = json.loads(r.stdout)
    assert (row['episodes'], row['excluded'], row['SR'], row['NE']) == (10, 1, 50.0, 4.5)
    # the percentile bootstrap written out by hand: 2000 resamples of the 10 episodes with numpy's seeded generator (seed 0),
    # each resample's mean, and the 2.5th / 97.5th percentiles by linear interpolation between the sorted means
    rng = np.random.default_rng(0)
    sr = [float(i < 5) for i in range(10)]
    means = sorted(sum(sr[int(j)] for j in rng.integers(0, 10, size=10)) / 10 for _ in range(2000))
    pct = lambda q: means[int((2000 - 1) * q)] + ((2000 - 1) * q - int((2000 - 1) * q)) * (means[int((2000 - 1) * q) + 1] - means[int((2000 - 1) * q)])
    assert (row['SR_lo'], row['SR_hi']) == pytest.approx((100 * pct(0.025), 100 * pct(0.975)), abs=1e-9)
    from route2step.metrics import aggregate              # the CLI's CIs are the library's seeded bootstrap, to the digit
    from route2step.results import read_records
    want = aggregate(read_records(st.path), ci=True)
    assert all(row[k] == pytest.approx(want[k]) for k in ('SR_lo', 'SR_hi', 'NE_lo', 'NE_hi', 'SPL_lo', 'SPL_hi'))


def test_data_check_against_real_files(shared_data, repo, tmp_path):
    # a data root laid out as the manifests say, holding the real files (symlinked, never copied into the repo)
    layout = {'datasets/R2R_VLNCE_v1-3/val_unseen/val_unseen.json.gz': 'r2r_vlnce/val_unseen/val_unseen.json.gz',
              'datasets/R2R_VLNCE_v1-3_preprocessed/val_unseen/val_unseen_gt.json.gz': 'r2r_vlnce/val_unseen/val_unseen_gt.json.gz',
              'datasets/FGR2R/FGR2R_val_unseen.json': 'fgr2r/FGR2R_val_unseen.json'}
    for dest, src in layout.items():
        (tmp_path / dest).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / dest).symlink_to(shared_data / src)
    r = run('data', 'check', '--data-root', str(tmp_path), '--only', 'r2r_ce', 'fgr2r', '--json', cwd=repo)
    assert r.returncode == 0, r.stderr
    status = {Path(s['path']).name: s['status'] for s in json.loads(r.stdout)}
    assert status['val_unseen.json.gz'] == status['val_unseen_gt.json.gz'] == status['FGR2R_val_unseen.json'] == 'ok'
    assert status['train.json.gz'] == 'missing'
    # a corrupted copy is caught by its checksum, and makes the check fail
    bad = tmp_path / 'datasets/FGR2R/FGR2R_val_unseen.json'
    bad.unlink(); bad.write_bytes((shared_data / 'fgr2r/FGR2R_val_unseen.json').read_bytes()[:-1] + b' ')
    r = run('data', 'check', '--data-root', str(tmp_path), '--only', 'fgr2r', cwd=repo)
    assert r.returncode == 1 and 'corrupt' in r.stdout and 'sha256' in r.stdout
    r = run('data', 'check', '--data-root', str(tmp_path), '--only', 'nope', cwd=repo)
    assert r.returncode == 2 and "unknown manifest id(s) ['nope']" in r.stderr


def test_every_repository_manifest_is_valid(repo):
    from route2step.manifests import load_manifests
    ms = load_manifests(repo / 'data_manifests')
    ids = {m.id for m in ms}
    assert {'r2r_ce', 'rxr_ce', 'fgr2r', 'landmark_rxr', 'matterport3d', 'qwen2_5_vl_3b', 'qwen2_5_vl_7b',
            'clip_vit_l14', 'all_minilm_l6_v2', 'route2step_checkpoints'} <= ids
    for m in ms:
        assert m.homepage.startswith('https://') and m.licence and m.how_to_get


def test_evaluate_and_sweep_bad_input_names_it():
    r = run('evaluate', '--profile', 'smoke', '--variant', 'nope')
    assert r.returncode == 2 and "unknown variant 'nope'" in r.stderr and 'level_separated' in r.stderr
    r = run('evaluate', '--profile', 'smoke', '--variant', 'expert_path', '--shard', '1')
    assert r.returncode == 2 and '--shard must look like i/n' in r.stderr
    r = run('sweep', '--profile', 'smoke', '--notebook', 'no_such_notebook', '--grid', 'a=1')
    assert r.returncode == 2 and 'no_such_notebook' in r.stderr


def test_rollouts_of_the_paper_profile_without_its_checkpoints_say_what_to_run():
    r = run('rollouts', '--profile', 'paper')
    assert r.returncode == 2 and "runs/paper/models/mag/final: no expert-path MAG (run `route2step train --module mag`)" in r.stderr


def test_variants_and_reproduce_bad_input_names_it(tmp_path):
    r = run('variants', '--profile', 'smoke', '--checkpoint', 'mag+Z')
    assert r.returncode == 2 and 'unknown correction checkpoint(s) mag+Z' in r.stderr and 'mag+A' in r.stderr
    prof = tmp_path / 'bad_lanes.yaml'
    prof.write_text('profile: bad_lanes\nresults_dir: runs/bad_lanes/results\nrun_dir: runs/bad_lanes\nreproduce: {lanes: two}\n')
    r = run('reproduce', '--profile', str(prof), cwd=Path(__file__).resolve().parent.parent)
    assert r.returncode == 2 and 'bad_lanes.yaml: reproduce.lanes must be a whole number >= 1' in r.stderr
    assert not (Path(__file__).resolve().parent.parent / 'runs' / 'bad_lanes').exists()    # nothing written


def test_profile_show_prints_the_released_protocols_rxr_options_and_their_sources():
    r = run('profile', 'show', 'paper')
    assert r.returncode == 0, r.stderr
    rxr = r.stdout.split('#   rxr:', 1)[1]
    for line in ('#     mia_resegmentation: true  (official: true; BUAA-GAMMA-LAB/Route2Step scripts/eval_qwen2_5_dual_rxr.sh l. 79',
                 '#     english_only: true  (official: true; BUAA-GAMMA-LAB/Route2Step scripts/eval_qwen2_5_dual_rxr.sh l. 78',
                 '#     allow_sliding: true  (official: true; habitat-lab v0.2.4 habitat/config/default_structured_configs.py l. 1335',
                 '#     single_model_jpeg_quality: 85  (official: 85; BUAA-GAMMA-LAB/Route2Step agent_single_action.py l. 160-168',
                 '#     spl_shortest_path: "simulator"  (official: "simulator"; habitat-lab v0.2.4 habitat/tasks/nav/nav.py l. 549-610'):
        assert line in rxr, line
    r2r = r.stdout.split('#   r2r:', 1)[1].split('#   rxr:', 1)[0]
    assert '#     mia_resegmentation: false  (official: false;' in r2r and '#     english_only: false  (official: false;' in r2r
