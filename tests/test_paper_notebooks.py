"""The paper notebooks through papermill on the smoke profile: every stage (world, encoder) and every notebook runs,
injected parameters are honoured (the `parameters` tag survives nbdev_clean), and each table and figure is written
with its provenance into the smoke profile's results folder."""
import json
import os
import subprocess
import sys
from pathlib import Path

import pandas as pd
import pytest

REPO = Path(__file__).resolve().parent.parent
EXE = str(Path(sys.executable).with_name('route2step'))
SMOKE = REPO / 'runs' / 'smoke' / 'results'


def test_every_paper_notebook_has_a_tagged_parameters_cell():
    for nb in sorted((REPO / 'nbs' / 'paper').glob('*.ipynb')):
        cells = json.loads(nb.read_text())['cells']
        tagged = [c for c in cells if 'parameters' in c.get('metadata', {}).get('tags', [])]
        assert len(tagged) == 1, f"{nb.name}: needs exactly one cell tagged 'parameters'"
        assert 'profile' in ''.join(tagged[0]['source'])


@pytest.fixture(scope='module')
def smoke_run(shared_data):
    pytest.importorskip('papermill'); pytest.importorskip('panda3d'); pytest.importorskip('open_clip')
    r = subprocess.run([EXE, 'reproduce', '--profile', 'smoke'], cwd=REPO, capture_output=True, text=True,
                       env={**os.environ, 'ROUTE2STEP_CONFORMANCE_DATA': str(shared_data)})
    assert r.returncode == 0, r.stdout[-2000:] + r.stderr[-3000:]
    return r.stdout


def provenance(rel):
    return json.loads((SMOKE / rel).read_text())


def test_every_notebook_ran(smoke_run):
    nbs = sorted(p.stem for p in (REPO / 'nbs' / 'paper').glob('*.ipynb'))
    assert f"all {len(nbs)} notebook(s) done" in smoke_run


def test_dataset_statistics(smoke_run):
    df = pd.read_csv(SMOKE / 'tables/dataset_statistics.csv')
    row = df[(df.dataset == 'r2r_vlnce') & (df.split == 'val_unseen')].iloc[0]
    assert (row.episodes, row.scenes, row.gt_trajectories, row.annotated) == (1839, 11, 1839, 1839)
    assert set(df[df.dataset == 'R2R_embedded'].split) == {'train', 'val_seen', 'val_unseen'}
    prov = provenance('tables/dataset_statistics.provenance.json')
    assert prov['profile'] == 'smoke'                       # the injected parameter, not the notebook's default
    assert any(i['path'].endswith('val_unseen_gt.json.gz') and len(i['sha256']) == 64 for i in prov['inputs'])
    assert not any(os.path.isabs(i['path']) for i in prov['inputs'] + prov['outputs'])


def test_embedded_world(smoke_run):
    df = pd.read_csv(SMOKE / 'tables/embedded_world_statistics.csv')
    assert list(df.split) == ['train', 'val_seen', 'val_unseen'] and (df.episodes > 0).all()
    assert provenance('tables/embedded_world_statistics.provenance.json')['profile'] == 'smoke'
    for f in ('embedded_world_episode.png', 'embedded_world_topdown.png'):
        assert (SMOKE / 'figures' / f).stat().st_size > 10_000


def test_espa_alignment_and_settings(smoke_run):
    df = pd.read_csv(SMOKE / 'tables/espa_alignment.csv')
    emb = df[df.data == 'embedded val_unseen']
    assert {'uniform split', 'E-SPA, action + duration', 'E-SPA, full'} <= set(emb.method)
    assert ((df.frame_step_accuracy >= 0) & (df.frame_step_accuracy <= 1)).all()
    fg = df[df.data.str.startswith('FG-R2R')]
    assert (fg.episodes == 1839).all()                       # every FG-R2R val_unseen instruction mapped and aligned
    s = pd.read_csv(SMOKE / 'tables/espa_settings.csv')
    assert s.set_index('setting').loc['lambda_sem', 'paper'] == '0.4'
    assert (SMOKE / 'figures/espa_cost_matrix.png').stat().st_size > 10_000


def test_mapping_accuracy_and_off_path_probe(smoke_run):
    m = pd.read_csv(SMOKE / 'tables/mapping_accuracy.csv')
    emb = m[m.data.str.startswith('embedded')].set_index(['data', 'method'])
    for split in ('train', 'val_unseen'):
        plain = emb.loc[(f'embedded {split} (FG-R2R format)', 'projection')]
        refined = emb.loc[(f'embedded {split} (FG-R2R format)', 'projection + turn refinement')]
        assert refined.boundary_error_frames <= plain.boundary_error_frames       # refinement never hurts here
        assert plain.failed == 0
    fg = m[m.data.str.startswith('FG-R2R')].iloc[0]
    assert fg.instructions == 1839 and 0 < fg.moved_by_refinement < fg.boundaries
    q = pd.read_csv(SMOKE / 'tables/off_path_queries.csv').set_index('perturbation')
    assert q.loc['all', 'accepted'] > 0 and 0 < q.loc['all', 'acceptance_rate'] <= 1
    p = pd.read_csv(SMOKE / 'tables/probe_reference_predictors.csv').set_index('predictor')
    assert p.loc['oracle', 'on-path'] == 100.0 and p.loc['oracle', 'deviated'] == 100.0
    assert p.loc['word-dropout paraphrase (p = 0.3)', 'on-path'] > 80
    assert (SMOKE / 'figures/off_path_examples.png').stat().st_size > 10_000


def test_module_training_and_configuration(smoke_run):
    t = pd.read_csv(SMOKE / 'tables/module_training.csv').set_index('module')
    assert set(t.index) == {'MIA', 'MAG'} and (t.queries > 0).all()
    assert ((t['value'] >= 0) & (t['value'] <= 100)).all() and (t['baseline value'] >= 0).all()
    c = pd.read_csv(SMOKE / 'tables/training_configuration.csv').set_index('configuration')
    assert c.loc['Weight decay', 'paper (MIA and MAG)'] == c.loc['Weight decay', 'code, paper profile (MIA)'] == '0.1'
    # the paper profile is not trained here: its global batch is what it runs per device times the launch's world size
    assert c.loc['Global batch size', 'code, paper profile (MIA)'] == "32 per device (8 x 4) x the launch's world size"
    assert c.loc['Global batch size', 'paper (MIA and MAG)'] == '128'
    assert (SMOKE / 'figures/module_training_curves.png').stat().st_size > 5_000
    # the smoke profile's one on-policy round, for MAG and the unified baseline alike (the same budget), counted in MAG's steps
    r = pd.read_csv(SMOKE / 'tables/on_policy_rounds.csv')
    assert sorted(r.module) == ['mag', 'unified'] and (r['round'] == 1).all() and (r.states > 0).all() and (r.episodes > 0).all()
    assert t.loc['MAG', 'steps'] == 6 + 2 and t.loc['MAG', 'on_policy_rounds'] == 1 and t.loc['MIA', 'on_policy_rounds'] == 0


def test_level_separation_tables(smoke_run):
    from route2step.navigation.variants import VARIANTS
    a = pd.read_csv(SMOKE / 'tables/correction_allocation.csv')
    assert list(a.variant) == [v for v, x in VARIANTS.items() if 'correction_allocation' in x.tables]
    assert (a.SR_lo <= a.SR).all() and (a.SR <= a.SR_hi).all() and (a.episodes == 3).all()
    acc = json.loads((REPO / 'runs/smoke/rollouts/supervision_account.json').read_text())
    row = a.set_index('variant')
    assert row.loc['expert_path', ['state_samples', 'action_samples']].tolist() == [0, 0]
    assert row.loc['level_separated', 'state_samples'] == acc['state_level_samples']['D_S'] > 0
    assert row.loc['level_separated', 'action_samples'] == acc['action_level_samples']['D_A (selective, Recovering only)']
    assert row.loc['conventional_dagger', 'action_samples'] == acc['action_level_samples']['DAgger (conventional, every policy state)']
    e = pd.read_csv(SMOKE / 'tables/execution_state.csv')
    assert list(e.variant) == ['implicit_recovery', 'fixed_normal', 'level_separated']
    assert list(e['m_t at inference']) == ['fixed Normal', 'fixed Normal', 'predicted']
    o = pd.read_csv(SMOKE / 'tables/ordering.csv')
    assert list(o.metric) == ['SR', 'SPL', 'nDTW']
    for f in ('level_separation.png', 'corrective_rollout.png'):
        assert (SMOKE / 'figures' / f).stat().st_size > 10_000


def test_sweep_is_tidy_resumable_and_checks_names(smoke_run, tmp_path):
    args = ['sweep', '--profile', 'smoke', '--notebook', 'espa_weights', '--grid', 'lambda_sem=0,0.4', '--grid', 'tau=0.2',
            '--out', str(tmp_path), '--quiet']
    r = subprocess.run([EXE, *args], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    df = pd.read_csv(tmp_path / 'espa_weights_sweep.csv')
    assert list(df.lambda_sem) == [0.0, 0.4] and list(df.tau) == [0.2, 0.2]
    assert ((df.within_2_frames >= 0) & (df.within_2_frames <= 1)).all()
    points = sorted((REPO / 'runs/smoke/sweeps/espa_weights').glob('*.json'))
    stamps = {p: p.stat().st_mtime_ns for p in points}
    assert subprocess.run([EXE, *args], cwd=REPO, capture_output=True).returncode == 0
    assert {p: p.stat().st_mtime_ns for p in points} == stamps            # finished points are not rerun
    bad = subprocess.run([EXE, 'sweep', '--profile', 'smoke', '--notebook', 'espa_weights', '--grid', 'lamda_sem=0'],
                         cwd=REPO, capture_output=True, text=True)
    assert bad.returncode == 2 and 'lamda_sem' in bad.stderr


def test_main_results_transfer_and_mia_direct(smoke_run):
    m = pd.read_csv(SMOKE / 'tables/main_results.csv')
    assert len(m) == 4 and (m.episodes == 3).all() and (m.SR_lo <= m.SR).all()      # with MAG told the true steps
    o = pd.read_csv(SMOKE / 'tables/episode_outcomes.csv').set_index('method')          # how each row's episodes end
    shares = ['success', 'stopped_past_goal', 'stopped_away', 'no_stop_near_goal', 'stuck', 'lost', 'excluded']
    assert list(o.index) == list(m.method) and (o[shares].sum(axis=1).round(6) == 100).all()
    assert (o.loc[m.method, 'success'].to_numpy().round(6) == m.SR.to_numpy().round(6)).all()   # the successes are SR
    ref = pd.read_csv(SMOKE / 'tables/main_results_paper_reference.csv').set_index('row')
    assert ref.loc['Route2Step (Ours)', 'r2r_SR'] == 55.3                 # the paper's number, as data
    t = pd.read_csv(SMOKE / 'tables/cross_policy_transfer.csv')
    assert list(t.setting) == ['base', '+MIA', 'base', '+MIA'] and t.dSR.notna().sum() == 2
    s = pd.read_csv(SMOKE / 'tables/semantic_progress_robustness.csv')
    assert list(s.checkpoint) == ['mia', 'mia+S', 'unified+SG']
    assert ((s['on-path'] >= 0) & (s['on-path'] <= 100)).all() and (s['deviated queries'] > 0).all()


def test_paired_recovery_routing_is_consistent(smoke_run):
    p = pd.read_csv(SMOKE / 'tables/paired_recovery_routing.csv').set_index('metric')
    trig, total = (int(x) for x in p.loc['Triggered episodes', 'count'].split('/'))
    assert total == 3 and 0 <= trig <= total
    if trig:
        moves = [int(p.loc[k, 'count']) for k in ('Success -> Success', 'Failure -> Failure', 'Failure -> Success', 'Success -> Failure')]
        assert sum(moves) == trig
    for f in ('recovery_routing_cases.png', 'execution_trace.png'):
        assert (SMOKE / 'figures' / f).stat().st_size > 10_000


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
    from route2step.deployment.deploy import check_trial_log
    logs = [f for f in (REPO / 'runs/smoke/deploy').glob('*/*.jsonl') if f.name not in ('trials.jsonl', 'rejects.jsonl')]
    assert len(logs) >= 5 and all(check_trial_log(f) == [] for f in logs)
    assert (SMOKE / 'figures/realworld_simulated_progress.png').stat().st_size > 5_000


def test_serve_and_robot_commands(smoke_run, tmp_path):
    """The deployment server started with one command, a simulated robot running trials against it, and a clean stop."""
    import signal, socket, time
    import httpx
    from route2step.deployment.deploy import check_trial_log, read_trials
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


def test_reproduce_records_its_timings(smoke_run):
    recs = [json.loads(p.read_text()) for p in (SMOKE / 'bench/reproduce.json', SMOKE / 'bench/reproduce_rerun.json') if p.exists()]
    b = max(recs, key=lambda r: r['created_utc'])           # this run's: a fresh one writes reproduce.json, a rerun reproduce_rerun.json
    f = b['figures']
    assert f['profile'] == 'smoke' and f['total_seconds'] > 0 and f['peak_rss_mib'] > 0
    assert {'world', 'rollouts', 'evaluate', 'trials', 'notebook level_separation', 'notebook real_world'} <= set(f['seconds'])


def test_a_second_reproduce_gives_identical_tables(smoke_run, shared_data):
    tables = sorted((SMOKE / 'tables').glob('*.csv')) + sorted(SMOKE.glob('*.csv'))
    before = {p: p.read_bytes() for p in tables}
    r = subprocess.run([EXE, 'reproduce', '--profile', 'smoke', '--force'], cwd=REPO, capture_output=True, text=True,
                       env={**os.environ, 'ROUTE2STEP_CONFORMANCE_DATA': str(shared_data)})
    assert r.returncode == 0, r.stderr[-2000:]
    assert 'cached' not in r.stdout                          # --force: every notebook ran again
    changed = [p.name for p in tables if p.read_bytes() != before[p]]
    assert not changed, f"tables differ between two runs: {changed}"


def test_a_run_from_scratch_gives_identical_tables(smoke_run, shared_data, tmp_path):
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
                           env={**os.environ, 'ROUTE2STEP_CONFORMANCE_DATA': str(shared_data)})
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


def test_a_finished_reproduce_is_not_recomputed(smoke_run, shared_data):
    env = {**os.environ, 'ROUTE2STEP_CONFORMANCE_DATA': str(shared_data)}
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
    assert v[['steering_balanced_accuracy', 'stopping_balanced_accuracy']].apply(lambda c: c.between(0, 1)).all().all()
    assert (v['test frames'] > 0).all()
    p = pd.read_csv(SMOKE / 'tables/vision_pretraining.csv')
    s = json.loads((REPO / 'runs/smoke/vision/vision.json').read_text())
    assert p['frames (train)'].iloc[0] == s['frames'] and 0 <= p['current room'].iloc[0] <= 1
    g = pd.read_csv(SMOKE / 'tables/module_gates.csv')
    assert len(g) == 6 and g.gate.str.startswith('MAG').sum() == 4 and g.gate.str.startswith('MIA').sum() == 2
    n = pd.read_csv(SMOKE / 'tables/navigation_gates.csv')
    assert n.gate.iloc[0].startswith('MAG with the true active sub-instruction') and len(n) == 4
    m = pd.read_csv(SMOKE / 'tables/main_results.csv')
    assert m.method.str.contains('true active sub-instruction').sum() == 1 and m.episodes.nunique() == 1


def test_reproduce_writes_the_run_report_and_episode_videos(smoke_run):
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
