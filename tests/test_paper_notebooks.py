"""The paper notebooks through papermill on the smoke profile: every stage (world, encoder) and every notebook runs,
injected parameters are honoured (the `parameters` tag survives nbdev_clean), and each table and figure is written
with its provenance into the smoke profile's results folder. The tables are checked against what the run deterministically
shows: recomputations from its records, scripted models, hand-made cases. The smoke run needs only the embedded world;
where the real conformance files are found (../shared/data, or ROUTE2STEP_CONFORMANCE_DATA) its tables hold their rows
too, and the tests of those rows (`shared_data`) skip elsewhere, saying so."""
import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from conftest import conformance_dir

REPO = Path(__file__).resolve().parent.parent
EXE = str(Path(sys.executable).with_name('route2step'))
SMOKE = REPO / 'runs' / 'smoke' / 'results'
EVAL = REPO / 'runs' / 'smoke' / 'eval'
# the smoke profile reads the real files from ROUTE2STEP_CONFORMANCE_DATA (default ../shared/data), as conftest does
ENV = {**os.environ, 'ROUTE2STEP_CONFORMANCE_DATA': str(conformance_dir())}


def test_every_paper_notebook_has_a_tagged_parameters_cell():
    for nb in sorted((REPO / 'nbs' / 'paper').glob('*.ipynb')):
        cells = json.loads(nb.read_text())['cells']
        tagged = [c for c in cells if 'parameters' in c.get('metadata', {}).get('tags', [])]
        assert len(tagged) == 1, f"{nb.name}: needs exactly one cell tagged 'parameters'"
        assert 'profile' in ''.join(tagged[0]['source'])


@pytest.fixture(scope='module')
def smoke_run():
    pytest.importorskip('papermill'); pytest.importorskip('panda3d'); pytest.importorskip('open_clip')
    r = subprocess.run([EXE, 'reproduce', '--profile', 'smoke'], cwd=REPO, capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    return r.stdout


def provenance(rel):
    return json.loads((SMOKE / rel).read_text())


def assert_figure(name, notebook=None):
    """A figure of the run: its provenance records this very PNG (bytes and sha256) and the PDF beside it, from the
    notebook named; the PNG decodes, and it holds a drawing (more than a few colours), not a blank canvas."""
    import hashlib
    from matplotlib.image import imread
    png = SMOKE / 'figures' / f'{name}.png'
    prov = json.loads((SMOKE / 'figures' / f'{name}.provenance.json').read_text())
    outs = {o['path']: o for o in prov['outputs']}
    rel = str(png.relative_to(REPO))
    assert rel in outs and rel[:-4] + '.pdf' in outs, (name, sorted(outs))
    data = png.read_bytes()
    assert (outs[rel]['bytes'], outs[rel]['sha256']) == (len(data), hashlib.sha256(data).hexdigest()), f"{name}.png is not the one its provenance records"
    if notebook: assert prov['source'] == f'nbs/paper/{notebook}.ipynb'
    img = imread(png)
    assert img.ndim == 3 and min(img.shape[:2]) >= 100, (name, img.shape)
    assert len(np.unique(img.reshape(-1, img.shape[-1]), axis=0)) > 16, f"{name}.png is (nearly) blank"


def test_every_notebook_ran(smoke_run):
    nbs = sorted(p.stem for p in (REPO / 'nbs' / 'paper').glob('*.ipynb'))
    assert f"all {len(nbs)} notebook(s) done" in smoke_run


def test_the_smoke_numbers_are_the_pinned_ones(smoke_run):
    """Every deterministic number of the smoke run (the Qwen2.5-VL backbone) equals tests/golden/smoke_smoke.json: each
    variant's NE / SR / SPL / nDTW, the module training and gate tables, E-SPA's boundary errors, the corrective sets'
    counts, the world. A changed one is a reviewed diff: `python tools/smoke_golden.py --profile smoke` rewrites the file
    and lists what changed."""
    sys.path.insert(0, str(REPO / 'tools'))
    from smoke_golden import values, diff
    pinned = json.loads((REPO / 'tests' / 'golden' / 'smoke_smoke.json').read_text())
    changed = diff(pinned, values(REPO / 'runs' / 'smoke'))
    assert not changed, "smoke values differ from tests/golden/smoke_smoke.json:\n  " + "\n  ".join(changed[:40])


def test_dataset_statistics(smoke_run):
    from route2step.data import load_split
    df = pd.read_csv(SMOKE / 'tables/dataset_statistics.csv')
    emb = df[df.dataset == 'R2R_embedded'].set_index('split')
    assert set(emb.index) == {'train', 'val_seen', 'val_unseen'}
    d = REPO / 'runs/smoke/world/datasets/R2R_embedded/val_unseen'
    sp = load_split(d / 'val_unseen.json.gz', d / 'val_unseen_gt.json.gz')               # the world's split, counted here
    assert (emb.loc['val_unseen', 'episodes'], emb.loc['val_unseen', 'scenes']) == (len(sp.episodes), len({e.scene_id for e in sp.episodes}))
    prov = provenance('tables/dataset_statistics.provenance.json')
    assert prov['profile'] == 'smoke'                       # the injected parameter, not the notebook's default
    assert any(i['path'].endswith('val_unseen_gt.json.gz') and len(i['sha256']) == 64 for i in prov['inputs'])
    assert not any(os.path.isabs(i['path']) for i in prov['inputs'] + prov['outputs'])


def test_dataset_statistics_of_the_real_files(smoke_run, shared_data):
    df = pd.read_csv(SMOKE / 'tables/dataset_statistics.csv')
    row = df[(df.dataset == 'r2r_vlnce') & (df.split == 'val_unseen')].iloc[0]
    assert (row.episodes, row.scenes, row.gt_trajectories, row.annotated) == (1839, 11, 1839, 1839)


def test_embedded_world(smoke_run):
    df = pd.read_csv(SMOKE / 'tables/embedded_world_statistics.csv')
    assert list(df.split) == ['train', 'val_seen', 'val_unseen'] and (df.episodes > 0).all()
    assert provenance('tables/embedded_world_statistics.provenance.json')['profile'] == 'smoke'
    for f in ('embedded_world_episode.png', 'embedded_world_topdown.png'):
        assert_figure(f[:-4])


def test_espa_alignment_and_settings(smoke_run):
    df = pd.read_csv(SMOKE / 'tables/espa_alignment.csv')
    emb = df[df.data == 'embedded val_unseen'].set_index('method')
    err, acc = emb.boundary_error_frames, emb.frame_step_accuracy
    # the paper's ordering, as the deterministic smoke table shows it: full E-SPA beats action + duration, which beats uniform
    assert err['E-SPA, full'] < err['uniform split'] and err['E-SPA, action + duration'] < err['uniform split']
    assert err['E-SPA, full'] <= err['E-SPA, action + duration'] and acc['E-SPA, full'] > acc['uniform split']
    n = emb.boundaries * emb.within_2_frames                 # a share of the boundaries: a whole count
    assert np.allclose(n, n.round()) and (emb.boundaries == emb.boundaries.iloc[0]).all()
    s = pd.read_csv(SMOKE / 'tables/espa_settings.csv')
    assert s.set_index('setting').loc['lambda_sem', 'paper'] == '0.4'
    assert_figure('espa_cost_matrix')


def test_espa_alignment_of_the_real_files(smoke_run, shared_data):
    df = pd.read_csv(SMOKE / 'tables/espa_alignment.csv')
    fg = df[df.data.str.startswith('FG-R2R')].set_index('method')
    assert (fg.episodes == 1839).all()                       # every FG-R2R val_unseen instruction mapped and aligned
    assert fg.loc['E-SPA, action + duration', 'boundary_error_frames'] < fg.loc['uniform split', 'boundary_error_frames']


def test_mapping_accuracy_and_off_path_probe(smoke_run):
    m = pd.read_csv(SMOKE / 'tables/mapping_accuracy.csv')
    emb = m[m.data.str.startswith('embedded')].set_index(['data', 'method'])
    for split in ('train', 'val_unseen'):
        plain = emb.loc[(f'embedded {split} (FG-R2R format)', 'projection')]
        refined = emb.loc[(f'embedded {split} (FG-R2R format)', 'projection + turn refinement')]
        assert refined.boundary_error_frames <= plain.boundary_error_frames       # refinement never hurts here
        assert plain.failed == 0
    q = pd.read_csv(SMOKE / 'tables/off_path_queries.csv').set_index('perturbation')
    assert q.loc['all', 'accepted'] > 0 and (q.acceptance_rate == q.accepted / q.segments_tried).all()
    kinds = q.drop(index='all')
    assert (kinds[['segments_tried', 'accepted', 'query_frames']].sum() == q.loc['all', ['segments_tried', 'accepted', 'query_frames']]).all()
    p = pd.read_csv(SMOKE / 'tables/probe_reference_predictors.csv').set_index('predictor')
    assert p.loc['oracle', 'on-path'] == 100.0 and p.loc['oracle', 'deviated'] == 100.0
    assert p.loc['word-dropout paraphrase (p = 0.3)', 'on-path'] > 80
    assert_figure('off_path_examples')


def test_mapping_accuracy_of_the_real_files(smoke_run, shared_data):
    m = pd.read_csv(SMOKE / 'tables/mapping_accuracy.csv')
    fg = m[m.data.str.startswith('FG-R2R')].iloc[0]
    assert (fg.instructions, fg.moved_by_refinement, fg.boundaries) == (1839, 603, 4848)   # as tests/test_conformance.py pins them


def test_module_training_and_configuration(smoke_run):
    t = pd.read_csv(SMOKE / 'tables/module_training.csv').set_index('module')
    assert set(t.index) == {'MIA', 'MAG'} and (t.queries > 0).all()
    hits = t['value'] * t.queries / 100                      # a share of the queries: a whole count
    assert np.allclose(hits, hits.round())
    # the baselines worked out from the expert's actions and the alignments alone (no rendering, no module): every
    # `stride`-th step of the first `max_episodes` episodes; the oracle MAG through the notebook's evaluation scores 100
    from route2step.core import MOVE_FORWARD
    from route2step.data import load_split
    from route2step.world.worlds import read_steps
    from route2step.world.render import FrameSource
    from route2step.modules.sft import eval_mag_next_action
    from route2step.pipeline.profile import load_profile
    S = load_profile('smoke', REPO).settings.sft
    d = REPO / 'runs/smoke/world/datasets/R2R_embedded/val_unseen'
    sp, truth = load_split(d / 'val_unseen.json.gz'), read_steps(d / 'val_unseen_steps.json')
    eps = sp.episodes[:S.eval.max_episodes]
    queries = [(e, step) for e in eps for step in range(0, sp.trajectories[e.episode_id].T, S.eval.stride)]
    forward = sum(sp.trajectories[e.episode_id].actions[step] == MOVE_FORWARD for e, step in queries)
    on_first = sum(truth[e.episode_id].active_index(step) == 0 for e, step in queries)
    assert t.loc['MAG', 'queries'] == t.loc['MIA', 'queries'] == len(queries)
    assert np.isclose(t.loc['MAG', 'baseline value'], 100 * forward / len(queries))
    assert np.isclose(t.loc['MIA', 'baseline value'], 100 * on_first / len(queries))
    fs = FrameSource(REPO / 'runs/smoke/world/scene_datasets', S.frame_width, S.frame_height)
    expert = lambda frames, e: sp.trajectories[e.episode_id].actions[len(frames) - 1]
    by_text = {e.instruction_text: e for e in eps}
    assert len(by_text) == len(eps)                          # the scripted module knows the episode by its text
    oracle = eval_mag_next_action(lambda text, st, frames: ([expert(frames, by_text[text])], None, None), eps, sp.trajectories, truth, fs,
                                  stride=S.eval.stride, max_episodes=S.eval.max_episodes)
    assert (oracle['accuracy'], oracle['queries']) == (100.0, len(queries))
    fs.close()
    c = pd.read_csv(SMOKE / 'tables/training_configuration.csv').set_index('configuration')
    assert c.loc['Weight decay', 'paper (MIA and MAG)'] == c.loc['Weight decay', 'code, paper profile (MIA)'] == '0.1'
    # the paper profile is not trained here: its global batch is what it runs per device times the launch's world size
    assert c.loc['Global batch size', 'code, paper profile (MIA)'] == "32 per device (8 x 4) x the launch's world size"
    assert c.loc['Global batch size', 'paper (MIA and MAG)'] == '128'
    assert_figure('module_training_curves')
    # the smoke profile's one on-policy round, for MAG and the unified baseline alike (the same budget)
    r = pd.read_csv(SMOKE / 'tables/on_policy_rounds.csv')
    assert sorted(r.module) == ['mag', 'unified'] and (r['round'] == 1).all() and (r.states > 0).all() and (r.episodes > 0).all()
    # module_training gives MAG's steps before its rounds (its caption says so); the round's own budget is in on_policy_rounds
    assert t.loc['MAG', 'steps'] == 6 and t.loc['MAG', 'on_policy_rounds'] == 1 and t.loc['MIA', 'on_policy_rounds'] == 0
    assert (r.budget == '2 steps').all()


def test_level_separation_tables(smoke_run):
    from route2step.navigation.variants import VARIANTS
    from route2step.results import read_records
    a = pd.read_csv(SMOKE / 'tables/correction_allocation.csv')
    assert list(a.variant) == [v for v, x in VARIANTS.items() if 'correction_allocation' in x.tables]
    assert (a.SR_lo <= a.SR).all() and (a.SR <= a.SR_hi).all() and (a.episodes == 3).all()
    for _, row in a.iterrows():                              # each row is its records' mean, recomputed here
        recs = read_records(EVAL / f'{row.variant}.jsonl')
        assert row.episodes == len(recs), row.variant
        assert np.isclose(row.SR, 100 * np.mean([r['SR'] for r in recs])) and np.isclose(row.NE, np.mean([r['NE'] for r in recs])), row.variant
        assert np.isclose(row.nDTW, 100 * np.mean([r['nDTW'] for r in recs])), row.variant
        assert np.isclose(row['collisions per episode'], np.mean([r['collisions'] for r in recs])), row.variant
    acc = json.loads((REPO / 'runs/smoke/rollouts/supervision_account.json').read_text())
    row = a.set_index('variant')
    assert row.loc['expert_path', ['state_samples', 'action_samples']].tolist() == [0, 0]
    assert row.loc['level_separated', 'state_samples'] == acc['D_S'] > 0
    assert row.loc['level_separated', 'action_samples'] == acc['D_A']
    assert row.loc['conventional_dagger', 'action_samples'] == acc['DAgger']
    e = pd.read_csv(SMOKE / 'tables/execution_state.csv')
    assert list(e.variant) == ['implicit_recovery', 'fixed_normal', 'level_separated']
    assert list(e['m_t at inference']) == ['fixed Normal', 'fixed Normal', 'predicted']
    o = pd.read_csv(SMOKE / 'tables/ordering.csv')
    assert list(o.metric) == ['SR', 'SPL', 'nDTW']
    for f in ('level_separation.png', 'corrective_rollout.png'):
        assert_figure(f[:-4])


def test_sweep_is_tidy_resumable_and_checks_names(smoke_run, tmp_path):
    args = ['sweep', '--profile', 'smoke', '--notebook', 'espa_weights', '--grid', 'lambda_sem=0,0.4', '--grid', 'tau=0.2',
            '--out', str(tmp_path), '--quiet']
    r = subprocess.run([EXE, *args], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    df = pd.read_csv(tmp_path / 'espa_weights_sweep.csv')
    assert list(df.lambda_sem) == [0.0, 0.4] and list(df.tau) == [0.2, 0.2]
    n = df.within_2_frames * df.boundaries                  # a share of the boundaries: a whole count, the same val_seen set
    assert np.allclose(n, n.round()) and df.boundaries.nunique() == 1 and df.episodes.nunique() == 1
    # each point is the espa_weights notebook's own result, written beside it
    for _, row in df.iterrows():
        point = json.loads((REPO / f'runs/smoke/sweeps/espa_weights/lambda_sem={row.lambda_sem:g}__tau={row.tau:g}.json').read_text())
        assert np.isclose(point['within_2_frames'], row.within_2_frames) and point['boundaries'] == row.boundaries
    points = sorted((REPO / 'runs/smoke/sweeps/espa_weights').glob('*.json'))
    stamps = {p: p.stat().st_mtime_ns for p in points}
    assert subprocess.run([EXE, *args], cwd=REPO, capture_output=True).returncode == 0
    assert {p: p.stat().st_mtime_ns for p in points} == stamps            # finished points are not rerun
    bad = subprocess.run([EXE, 'sweep', '--profile', 'smoke', '--notebook', 'espa_weights', '--grid', 'lamda_sem=0'],
                         cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 2 and 'lamda_sem' in bad.stderr


def test_main_results_transfer_and_mia_direct(smoke_run):
    from route2step.results import read_records
    from route2step.navigation.run_report import MAIN_RESULTS_METHODS
    m = pd.read_csv(SMOKE / 'tables/main_results.csv')
    assert len(m) == 4 and (m.episodes == 3).all() and (m.SR_lo <= m.SR).all()      # with MAG told the true steps
    for (_, row), name in zip(m.iterrows(), MAIN_RESULTS_METHODS):                      # each row is its records' mean
        recs = read_records(EVAL / f'{name}.jsonl')
        assert np.isclose(row.SR, 100 * np.mean([r['SR'] for r in recs])) and np.isclose(row.NE, np.mean([r['NE'] for r in recs])), name
        assert np.isclose(row.SPL, 100 * np.mean([r['SPL'] for r in recs])), name
    o = pd.read_csv(SMOKE / 'tables/episode_outcomes.csv').set_index('method')          # how each row's episodes end
    shares = ['success', 'stopped_past_goal', 'stopped_away', 'no_stop_near_goal', 'stuck', 'lost', 'excluded']
    assert list(o.index) == list(m.method) and (o[shares].sum(axis=1).round(6) == 100).all()
    assert (o.loc[m.method, 'success'].to_numpy().round(6) == m.SR.to_numpy().round(6)).all()   # the successes are SR
    ref = pd.read_csv(SMOKE / 'tables/main_results_paper_reference.csv').set_index('row')
    assert ref.loc['Route2Step (Ours)', 'r2r_SR'] == 55.3                 # the paper's number, as data
    t = pd.read_csv(SMOKE / 'tables/cross_policy_transfer.csv')
    assert list(t.setting) == ['base', '+MIA', 'base', '+MIA'] and t.dSR.notna().sum() == 2
    s = pd.read_csv(SMOKE / 'tables/semantic_progress_robustness.csv')
    assert list(s.checkpoint) == ['mia', 'mia+S', 'unified+SG'] and (s['deviated queries'] > 0).all()
    for col in ('on-path', 'deviated'):                      # shares of the queries: whole counts, with their binomial CI
        n = s[f'{col} queries' if col == 'on-path' else 'deviated queries']
        hits = s[col] * n / 100
        assert np.allclose(hits, hits.round()), col
        assert np.allclose(s[f'{col} ±95%'], 196 * np.sqrt(s[col] / 100 * (1 - s[col] / 100) / n)), col


def test_paired_recovery_routing_is_consistent(smoke_run):
    from route2step.results import read_records
    from route2step.navigation.variants import recovery_routing_rows
    p = pd.read_csv(SMOKE / 'tables/paired_recovery_routing.csv').set_index('metric')
    # the triggered subset counted here from the level-separated records
    recs = {r['episode_id']: r for r in read_records(EVAL / 'level_separated.jsonl')}
    trig = [i for i, r in recs.items() if any(d.get('state') == 'Recovering' for d in r['decisions'])]
    assert p.loc['Triggered episodes', 'count'] == f"{len(trig)}/3"
    moves = ('Success -> Success', 'Failure -> Failure', 'Failure -> Success', 'Success -> Failure')
    if trig: assert sum(int(p.loc[k, 'count']) for k in moves) == len(trig)
    else: assert list(p.index) == ['Triggered episodes']
    # the table's rows on the smoke records, with one episode made to trigger and to change outcome: the consistency checked
    # on a case where it applies whatever the smoke MAG did
    fixed = {r['episode_id']: r for r in read_records(EVAL / 'fixed_normal.jsonl')}
    i = sorted(recs)[0]
    made = {**recs, i: {**recs[i], 'SR': 1.0 - fixed[i]['SR'], 'decisions': recs[i]['decisions'] + [{'state': 'Recovering'}]}}
    rows = {r['metric']: r['count'] for r in recovery_routing_rows(fixed, made, sorted(recs))}
    n = len(set(trig) | {i})
    assert rows['Triggered episodes'] == f"{n}/3" and sum(int(rows[k]) for k in moves) == n
    assert int(rows['Failure -> Success']) + int(rows['Success -> Failure']) >= 1
    for f in ('recovery_routing_cases.png', 'execution_trace.png'):
        assert_figure(f[:-4])


def test_real_world_tables(smoke_run):
    t = pd.read_csv(SMOKE / 'tables/realworld_tasks_paper.csv', keep_default_na=False)
    total = t[t.ID == 'Total'].iloc[0]
    assert (total.Trials, total.R2S, total['Environment / route summary']) == (33, '19/33', '2 indoor + 7 outdoor tasks')
    assert t.set_index('ID').loc['I-1', ['R2S', 'SV', 'SV+MIA']].tolist() == ['3/5', '0/5', '0/5']
    c = pd.read_csv(SMOKE / 'tables/realworld_controlled_paper.csv')
    assert c.iloc[1].tolist() == ['Avg. progress', '2.2 / 7', '4.0 / 7', '5.0 / 7']
    s = pd.read_csv(SMOKE / 'tables/realworld_tasks_simulated.csv', keep_default_na=False)
    assert list(s.ID) == ['S-1', 'S-2', 'Total'] and s.set_index('ID').loc['Total', 'Trials'] == 2   # smoke: 2 tasks x 1 trial
    sc = pd.read_csv(SMOKE / 'tables/realworld_controlled_simulated.csv')
    assert list(sc.columns) == ['Metric', 'frozen unified', 'frozen unified +MIA', 'Route2Step']
    assert all(v.endswith('/ 1') for v in sc.iloc[0, 1:])
    from route2step.deployment.trial_logs import check_trial_log
    logs = [f for f in (REPO / 'runs/smoke/deploy').glob('*/*.jsonl') if f.name not in ('trials.jsonl', 'rejects.jsonl')]
    assert len(logs) >= 5 and all(check_trial_log(f) == [] for f in logs)
    assert_figure('realworld_simulated_progress')


def test_serve_and_robot_commands(smoke_run, tmp_path):
    """The deployment server started with one command, a simulated robot running trials against it, and a clean stop."""
    import signal, socket, time
    import httpx
    from route2step.deployment.trial_logs import check_trial_log, read_trials
    with socket.socket() as s: s.bind(('127.0.0.1', 0)); port = s.getsockname()[1]
    url = f'http://127.0.0.1:{port}'
    import secrets
    token = secrets.token_urlsafe(32)
    env = {**os.environ, 'ROUTE2STEP_TOKEN': token}                    # the server and the robot share it
    srv = subprocess.Popen([EXE, 'serve', '--profile', 'smoke', '--port', str(port), '--log-dir', str(tmp_path / 'logs'), '--max-steps', '6'],
                           cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    try:
        t0 = time.time()
        while True:
            try:
                h = httpx.get(url + '/health', timeout=1, headers={'Authorization': f'Bearer {token}'})
                if h.status_code == 200: break
            except httpx.HTTPError: pass
            assert srv.poll() is None and time.time() - t0 < 120, 'server did not start'
            time.sleep(0.2)
        assert h.json()['method'] == 'level_separated' and h.json()['agent'] == 'Route2StepAgent'
        r = subprocess.run([EXE, 'robot', '--profile', 'smoke', '--server', url, '--trials', '2'], cwd=REPO, capture_output=True, text=True,
                           env={k: v for k, v in os.environ.items() if k != 'ROUTE2STEP_TOKEN'})
        assert r.returncode == 2 and 'refused the token (401)' in r.stderr          # no token: not one trial
        r = subprocess.run([EXE, 'robot', '--profile', 'smoke', '--server', url, '--trials', '2'], cwd=REPO, capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr[-2000:]
        assert r.stdout.count('trial ') == 2 and 'latency p50' in r.stdout
    finally:
        srv.send_signal(signal.SIGINT)
        out = srv.communicate(timeout=60)[0]
    assert srv.returncode == 0, out[-2000:]
    assert '2 trial(s) logged' in out and token not in out                # a token it was given is never printed
    ends = read_trials(tmp_path / 'logs')
    assert len(ends) == 2 and all(e['outcome'] in ('success', 'failure') and e['frames_received'] >= 1 for e in ends)
    assert all(check_trial_log(tmp_path / 'logs' / f"{e['session_id']}.jsonl") == [] for e in ends)
    r = subprocess.run([EXE, 'robot', '--profile', 'smoke', '--server', 'http://127.0.0.1:9'], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 2 and 'no deployment server at http://127.0.0.1:9' in r.stderr
    r = subprocess.run([EXE, 'serve', '--profile', 'smoke', '--method', 'nope'], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 2 and "unknown method 'nope'" in r.stderr


def _serve(port, log_dir, env):
    "A `route2step serve` process of the smoke profile, once it answers /health."
    import time
    import httpx
    srv = subprocess.Popen([EXE, 'serve', '--profile', 'smoke', '--port', str(port), '--log-dir', str(log_dir), '--max-steps', '6'],
                           cwd=REPO, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    deadline = time.monotonic() + 120
    while True:
        try:
            if httpx.get(f'http://127.0.0.1:{port}/health', timeout=1).status_code == 200: return srv
        except httpx.HTTPError: pass
        assert srv.poll() is None and time.monotonic() < deadline, 'server did not start'
        time.sleep(0.2)


def test_serve_recovers_a_killed_trial_and_stops_on_sigterm(smoke_run, tmp_path):
    """A real `route2step serve` killed (SIGKILL) mid-trial leaves the trial's log without an end line; started again on
    the folder it closes that trial as interrupted and counts it; SIGTERM stops it with its summary printed."""
    import secrets, signal, socket
    import httpx
    import numpy as np
    from route2step.deployment.limits import encode_jpeg
    from route2step.deployment.trial_logs import check_trial_log, read_trial_log, read_trials
    with socket.socket() as s: s.bind(('127.0.0.1', 0)); port = s.getsockname()[1]
    token = secrets.token_urlsafe(32)
    env, H = {**os.environ, 'ROUTE2STEP_TOKEN': token}, {'Authorization': f'Bearer {token}'}
    url, logs = f'http://127.0.0.1:{port}', tmp_path / 'logs'
    srv = _serve(port, logs, env)
    try:
        sid = httpx.post(url + '/sessions', json={'instruction': 'Walk to the door.'}, headers=H, timeout=30).json()['session_id']
        r = httpx.post(f'{url}/sessions/{sid}/frames', params={'frame_index': 0}, content=encode_jpeg(np.zeros((48, 64, 3), np.uint8)),
                       headers={**H, 'content-type': 'image/jpeg'}, timeout=120)
        assert r.status_code == 200, r.text
    finally:
        srv.kill(); srv.communicate(timeout=60)
    assert srv.returncode == -signal.SIGKILL
    assert [l['event'] for l in read_trial_log(logs / f'{sid}.jsonl')] == ['start', 'frame']      # killed: no end line
    srv = _serve(port, logs, env)
    try:
        h = httpx.get(url + '/health', headers=H, timeout=10).json()
        assert h['trials_logged'] == 1                                   # the counter goes on from what the folder holds
    finally:
        srv.send_signal(signal.SIGTERM)
        out = srv.communicate(timeout=60)[0]
    assert srv.returncode == 0, out[-2000:]
    assert 'stopped; 1 trial(s) logged' in out and 'as interrupted' in out, out[-2000:]
    end = read_trial_log(logs / f'{sid}.jsonl')[-1]
    assert (end['event'], end['outcome'], end['frames_received']) == ('end', 'interrupted', 1)
    assert check_trial_log(logs / f'{sid}.jsonl') == [] and [e['session_id'] for e in read_trials(logs)] == [sid]


def test_the_readme_deploys_safely(smoke_run, tmp_path):
    """The README's "Deploy safely" lines, run as written but on loopback and with the smoke profile: the token, the
    certificate with an IP SAN, the server over TLS with the token, a robot trial through it. The install line is what
    `make venv` runs; the firewall line needs root and is checked word for word, not run."""
    import re, signal, socket, time
    import httpx
    text = (REPO / 'README.md').read_text()
    section = text.split('## Deploy safely', 1)[1].split('\n## ', 1)[0]
    lines = re.search(r'```bash\n(.*?)```', section, re.S).group(1).strip().splitlines()
    assert [l.split()[0] for l in lines] == ['pip', 'umask', 'openssl', 'sudo', 'route2step', 'route2step']
    assert lines[0] == "pip install '.[deploy,models,world]'" and 'deploy' in (REPO / 'setup.py').read_text()
    assert lines[3] == 'sudo ufw default deny incoming && sudo ufw allow from 192.168.1.30 to any port 8765 proto tcp && sudo ufw enable'
    with socket.socket() as s: s.bind(('127.0.0.1', 0)); port = s.getsockname()[1]
    def here(l):                                            # the line on loopback, a free port, the smoke profile, this venv's commands
        l = l.replace('192.168.1.20', '127.0.0.1').replace('8765', str(port)).replace('--profile embedded', f'--profile {REPO / "configs/smoke.yaml"}')
        for f in ('robot.token', 'server.crt', 'server.key'): l = l.replace(f, str(tmp_path / f))   # run from the repository
        l = re.sub(r'^route2step ', f'{EXE} ', l)
        return re.sub(r'(^|&& )python ', lambda m: f'{m.group(1)}{sys.executable} ', l)
    env = {k: v for k, v in os.environ.items() if k != 'ROUTE2STEP_TOKEN'}
    for l in lines[1:3]:
        r = subprocess.run(['bash', '-c', here(l)], cwd=REPO, capture_output=True, text=True, env=env)
        assert r.returncode == 0, (l, r.stderr[-2000:])
    assert (tmp_path / 'robot.token').stat().st_mode & 0o077 == 0                  # readable by the owner only
    assert 'IP Address:127.0.0.1' in subprocess.run(['openssl', 'x509', '-in', str(tmp_path / 'server.crt'), '-noout', '-ext', 'subjectAltName'],
                                                    capture_output=True, text=True).stdout
    srv = subprocess.Popen(['bash', '-c', 'exec ' + here(lines[4]) + f' --log-dir {tmp_path / "logs"} --max-steps 6'], cwd=REPO,
                           stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, env=env)
    import ssl
    ctx = ssl.create_default_context(cafile=str(tmp_path / 'server.crt'))
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                if httpx.get(f'https://127.0.0.1:{port}/health', verify=ctx, timeout=1).status_code == 200: break
            except httpx.HTTPError: pass
            assert srv.poll() is None and time.monotonic() < deadline, 'server did not start'
            time.sleep(0.2)
        r = subprocess.run(['bash', '-c', here(lines[5]) + ' --trials 1'], cwd=REPO, capture_output=True, text=True, env=env)
        assert r.returncode == 0, r.stderr[-2000:]
        assert r.stdout.count('trial ') == 1
    finally:
        srv.send_signal(signal.SIGTERM)
        out = srv.communicate(timeout=60)[0]
    assert srv.returncode == 0 and 'stopped; 1 trial(s) logged' in out, out[-2000:]
    assert (tmp_path / 'robot.token').read_text().strip() not in out


def test_reproduce_records_its_timings(smoke_run):
    recs = [json.loads(p.read_text()) for p in (SMOKE / 'bench/reproduce.json', SMOKE / 'bench/reproduce_rerun.json') if p.exists()]
    b = max(recs, key=lambda r: r['created_utc'])           # this run's: a fresh one writes reproduce.json, a rerun reproduce_rerun.json
    f = b['figures']
    assert f['profile'] == 'smoke' and f['total_seconds'] > 0 and f['peak_rss_mib'] > 0
    # one entry per stage as the scheduler ran it: evaluate is one stage per variant, and its checks stage
    assert {'world', 'rollouts', 'evaluate checks', 'evaluate level_separated', 'trials', 'notebook level_separation', 'notebook real_world'} <= set(f['seconds'])
    # which record this run wrote follows from how it started (each kind is pinned in tests/test_reproduce_record.py)
    assert b['benchmark'] == ('reproduce' if f['fresh'] else 'reproduce_rerun')
    assert list(b['goals']) == (['total_with_install_seconds'] if f['fresh'] else ['total_seconds'])


def test_a_second_reproduce_gives_identical_tables(smoke_run):
    tables = sorted((SMOKE / 'tables').glob('*.csv')) + sorted(SMOKE.glob('*.csv'))
    before = {p: p.read_bytes() for p in tables}
    r = subprocess.run([EXE, 'reproduce', '--profile', 'smoke', '--force'], cwd=REPO, capture_output=True, text=True,
                       env=ENV)
    assert r.returncode == 0, r.stderr[-2000:]
    assert 'cached' not in r.stdout                          # --force: every notebook ran again
    changed = [p.name for p in tables if p.read_bytes() != before[p]]
    assert not changed, f"tables differ between two runs: {changed}"


def test_a_run_from_scratch_gives_identical_tables(smoke_run, tmp_path):
    """The whole chain again, world to notebooks, in a second run folder (the smoke profile under another name): every
    table is the same byte for byte, but for wall-clock columns and the profile's name."""
    import shutil
    again = REPO / 'runs' / 'smoke_again'
    shutil.rmtree(again, ignore_errors=True)
    prof = tmp_path / 'smoke_again.yaml'
    prof.write_text((REPO / 'configs' / 'smoke.yaml').read_text().replace('runs/smoke', 'runs/smoke_again')
                    .replace('\nprofile: smoke\n', '\nprofile: smoke_again\n'))
    try:
        r = subprocess.run([EXE, 'reproduce', '--profile', str(prof)], cwd=REPO, capture_output=True, text=True,
                           env=ENV)
        assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
        tables = sorted((SMOKE / 'tables').glob('*.csv'))
        assert len(tables) > 20 and sorted(p.name for p in (again / 'results' / 'tables').glob('*.csv')) == [p.name for p in tables]
        differ = []
        for p in tables:
            a = pd.read_csv(p).drop(columns=['train_minutes'], errors='ignore')
            b = pd.read_csv(again / 'results' / 'tables' / p.name).drop(columns=['train_minutes'], errors='ignore')
            b.columns = [c.replace('smoke_again', 'smoke') for c in b.columns]
            if not a.equals(b): differ.append(p.name)
        assert not differ, f"tables differ between two runs from scratch: {differ}"
    finally:
        shutil.rmtree(again, ignore_errors=True)


def test_a_finished_reproduce_is_not_recomputed(smoke_run):
    env = ENV
    r = subprocess.run([EXE, 'reproduce', '--profile', 'smoke'], cwd=REPO, capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr[-2000:]
    n = len(list((REPO / 'nbs' / 'paper').glob('*.ipynb')))
    assert f'({n} cached)' in r.stdout, r.stdout[-2000:]
    out = SMOKE / 'tables' / 'realworld_tasks_paper.md'
    out.unlink()                                             # an output gone: its notebook runs again, the others stay cached
    r = subprocess.run([EXE, 'reproduce', '--profile', 'smoke'], cwd=REPO, capture_output=True, text=True, env=env)
    assert r.returncode == 0 and f'({n - 1} cached)' in r.stdout and out.exists(), r.stdout[-2000:]
    assert 'real_world.ipynb ...' in r.stdout


def test_vision_pretraining_and_the_gate_tables(smoke_run):
    v = pd.read_csv(SMOKE / 'tables/vision_probes.csv').set_index('features')
    assert {'raw pixels (16x12 thumbnails)', 'pretrained tower (route2step vision)', 'frozen random tower (the models before this stage)'} <= set(v.index)
    assert (v['test frames'] > 0).all() and v['test frames'].nunique() == 1 and v['train frames'].nunique() == 1   # one probe set
    # what the deterministic smoke table shows: E-SPA's trained frame encoder stops better than raw pixels and a random tower
    stop = v['stopping_balanced_accuracy']
    assert stop["E-SPA's frame encoder"] > stop['raw pixels (16x12 thumbnails)'] and stop["E-SPA's frame encoder"] > stop['frozen random tower (the models before this stage)']
    p = pd.read_csv(SMOKE / 'tables/vision_pretraining.csv').iloc[0]
    # worked out apart from the stage's summary: its steps from the settings (epochs x whole batches of the frames), its
    # parameters from the saved weights, its last loss from the training log it wrote step by step
    from safetensors.numpy import load_file
    from route2step.pipeline.training import vision_settings
    from route2step.pipeline.profile import load_profile
    vc = vision_settings(load_profile('smoke', REPO))
    log = [json.loads(line) for line in (REPO / 'runs/smoke/vision/history.jsonl').read_text().splitlines()]
    weights = load_file(REPO / 'runs/smoke/vision/tower.safetensors')
    assert p['steps'] == len(log) == vc.epochs * (p['frames (train)'] // vc.batch_size) and [r['step'] for r in log] == list(range(1, len(log) + 1))
    assert p['parameters'] == sum(w.size for w in weights.values())
    assert np.isclose(p['final loss'], log[-1]['loss'], rtol=1e-3)
    g = pd.read_csv(SMOKE / 'tables/module_gates.csv')
    assert len(g) == 6 and g.gate.str.startswith('MAG').sum() == 4 and g.gate.str.startswith('MIA').sum() == 2
    n = pd.read_csv(SMOKE / 'tables/navigation_gates.csv')
    assert n.gate.iloc[0].startswith('MAG with the true active sub-instruction') and len(n) == 4
    m = pd.read_csv(SMOKE / 'tables/main_results.csv')
    assert m.method.str.contains('true active sub-instruction').sum() == 1 and m.episodes.nunique() == 1


def test_reproduce_writes_the_run_report_and_episode_videos(smoke_run, tmp_path):
    "The report stage: videos of a few episodes of each main-results method, and the run's page linking them."
    from route2step.navigation.run_report import check_page, MAIN_RESULTS_METHODS
    from route2step.navigation.video import video_info
    from route2step.results import read_records
    run = REPO / 'runs' / 'smoke'
    page = run / 'report' / 'index.html'
    assert check_page(page) == []
    text = page.read_text()
    for m in MAIN_RESULTS_METHODS:
        vids = sorted((run / 'videos' / m).glob('*.mp4'))
        assert len(vids) == 3, (m, vids)                                  # the smoke profile's 3 evaluation episodes
        recs = {r['episode_id']: r for r in read_records(run / 'eval' / f'{m}.jsonl')}
        v = vids[0]
        assert video_info(v)['frames'] == len(recs[v.stem]['positions'])
        assert f'href="../videos/{m}/{v.name}"' in text
    assert 'unified → level_separated' in text
    # the page shows what each episode asked: the evaluation split's instructions, in the rows and the player's links
    from markupsafe import escape
    from route2step.data import load_split
    sp = load_split(run / 'world/datasets/R2R_embedded/val_unseen/val_unseen.json.gz')
    ids = {r['episode_id'] for r in read_records(run / 'eval' / 'unified.jsonl')}
    for e in sp.episodes:
        if e.episode_id in ids: assert f'title="{escape(e.instruction_text)}">{escape(e.instruction_text)}</td>' in text, e.episode_id
    # the run folder names its profile, so `route2step video` on its records needs no --profile (it was: embedded)
    assert json.loads((run / "route2step-profile.json").read_text())['profile'] == 'smoke'
    eid = sorted(ids)[0]
    r = subprocess.run([EXE, 'video', 'runs/smoke/eval/unified.jsonl', '--episode', eid, '--out', str(tmp_path)], cwd=REPO,
                       capture_output=True, text=True, env=ENV)
    assert r.returncode == 0, r.stderr
    assert 'video: profile smoke (from runs/smoke/route2step-profile.json)' in r.stderr and (tmp_path / f'{eid}.mp4').is_file()
