"""Episode videos and the run report as a user meets them: `route2step video` and `route2step report` on a smoke world's
records, the videos decoded frame by frame, the page parsed with every link resolved, and the page loaded in a
headless Chromium (Debian's `chromium` + `chromium-driver`, driven by selenium) where sorting, filtering, the paired
comparison and the video player are used as a reader would. The browser test skips, saying why, where no browser is
installed; `.ci/run` installs one."""
import json
import os
import shutil
import subprocess
import sys
from functools import partial
from pathlib import Path

import pytest

pytest.importorskip('panda3d'); pytest.importorskip('imageio_ffmpeg')

from route2step.data import load_split
from route2step.world.embedded import EmbeddedEnv
from route2step.navigation.evaluate import evaluate, ForwardAgent, GTReplayAgent
from route2step.results import read_records
from route2step.navigation.run_report import check_page
from route2step.navigation.video import video_info, FRAME_SIZE
from route2step.world.worlds import build_world

EXE = str(Path(sys.executable).with_name('route2step'))


def run(*args, cwd=None):
    return subprocess.run([EXE, *args], capture_output=True, text=True, cwd=cwd, env={**os.environ, 'OMP_NUM_THREADS': '1'})


@pytest.fixture(scope='module')
def smoke_run(tmp_path_factory):
    "A smoke world, a profile file pointing at it, and two methods' records (gt replay: successes; forward walker: failures)."
    d = tmp_path_factory.mktemp('report')
    build_world(d / 'world', 'smoke', seed=6, progress=False)
    prof = d / 'p.yaml'
    prof.write_text(f"profile: t\nrun_dir: {d / 'run'}\nresults_dir: {d / 'run/results'}\n"
                    f"world: {{preset: smoke, seed: 6, out: {d / 'world'}}}\nsensor: {{width: 64, height: 48}}\n")
    sp = load_split(d / 'world/datasets/R2R_embedded/val_unseen/val_unseen.json.gz')
    make_env = partial(EmbeddedEnv, str(d / 'world/scene_datasets'), width=32, height=24)
    evaluate(make_env, partial(GTReplayAgent, sp.gt), sp.episodes, d / 'run/eval/gt.jsonl', progress=False)
    evaluate(make_env, ForwardAgent, sp.episodes, d / 'run/eval/forward.jsonl', progress=False)
    return d, prof


def test_video_of_one_episode(smoke_run):
    d, prof = smoke_run
    rec = read_records(d / 'run/eval/forward.jsonl')[1]
    r = run('video', str(d / 'run/eval/forward.jsonl'), '--episode', rec['episode_id'], '--profile', str(prof), '--split', 'val_unseen')
    assert r.returncode == 0, r.stderr
    v = d / 'run/videos/forward' / f"{rec['episode_id']}.mp4"
    assert v.is_file() and str(v.relative_to(d)) in r.stdout.replace(str(d) + '/', '')
    info = video_info(v)
    assert (info['frames'], info['width'], info['height']) == (len(rec['positions']), *FRAME_SIZE)   # one frame per step (+ the start)
    side = v.with_suffix('.json')                       # the episode's JSON beside it, readable as the video is (not 0600)
    assert side.is_file() and side.stat().st_mode & 0o777 == v.stat().st_mode & 0o777


def test_video_bad_input_names_it_and_writes_nothing(smoke_run):
    d, prof = smoke_run
    r = run('video', str(d / 'run/eval/forward.jsonl'), '--episode', 'nope', '--profile', str(prof), '--split', 'val_unseen')
    assert r.returncode == 2 and 'forward.jsonl: no record of episode(s) nope' in r.stderr
    assert not (d / 'run/videos/forward/nope.mp4').exists()
    bad = d / 'bad/eval/m.jsonl'; bad.parent.mkdir(parents=True)
    rec = read_records(d / 'run/eval/forward.jsonl')[0]
    bad.write_text(json.dumps({**rec, 'actions': [7] * len(rec['actions'])}) + '\n')        # an action id that does not exist
    r = run('video', str(bad), '--episode', rec['episode_id'], '--profile', str(prof), '--split', 'val_unseen')
    assert r.returncode == 2 and f"m.jsonl: episode {rec['episode_id']}: field 'actions'" in r.stderr, r.stderr
    assert not (d / 'bad/videos').exists() or not any((d / 'bad/videos').rglob('*.mp4'))


@pytest.fixture(scope='module')
def report(smoke_run):
    d, prof = smoke_run
    for m in ('gt', 'forward'):
        r = run('video', str(d / f'run/eval/{m}.jsonl'), '--which', 'all', '--profile', str(prof), '--split', 'val_unseen')
        assert r.returncode == 0, r.stderr
    r = run('report', str(d / 'run'), '--pair', 'gt', 'forward')
    assert r.returncode == 0, r.stderr
    return d / 'run/report/index.html'


def test_report_parses_and_every_link_resolves(smoke_run, report):
    d, _ = smoke_run
    assert check_page(report) == []
    text = report.read_text()
    n = sum(len(read_records(d / f'run/eval/{m}.jsonl')) for m in ('gt', 'forward'))
    assert text.count('<tr data-method=') == n
    assert text.count('class="vid" href="../videos/') >= n                  # every episode of both methods has its video
    assert 'http://' not in text and 'https://' not in text                 # self-contained


def _browser():
    try:
        from selenium import webdriver
        from selenium.webdriver.chrome.service import Service
    except ImportError:
        pytest.skip("selenium is not installed (it is in route2step[dev]; run `make venv`)")
    exe = next((shutil.which(n) for n in ('chromium', 'chromium-browser', 'google-chrome') if shutil.which(n)), None)
    drv = shutil.which('chromedriver')
    if not exe or not drv:
        pytest.skip("no headless browser here: install Debian's chromium and chromium-driver "
                    "(apt-get install chromium chromium-driver; .ci/run does) to run the report's browser test")
    o = webdriver.ChromeOptions()
    o.binary_location = exe
    for a in ('--headless=new', '--no-sandbox', '--disable-gpu', '--disable-dev-shm-usage', '--window-size=1280,1000',
              '--autoplay-policy=no-user-gesture-required'):
        o.add_argument(a)
    o.set_capability('goog:loggingPrefs', {'browser': 'ALL'})
    return webdriver.Chrome(options=o, service=Service(drv))


def test_report_in_a_headless_browser(smoke_run, report):
    from selenium.webdriver.common.by import By
    from selenium.webdriver.support.ui import Select, WebDriverWait
    d, _ = smoke_run
    recs = {m: read_records(d / f'run/eval/{m}.jsonl') for m in ('gt', 'forward')}
    b = _browser()
    try:
        b.get(report.as_uri())
        def visible(col):
            return b.execute_script("return Array.from(document.querySelectorAll('#episodes tbody tr')).filter(r => !r.hidden)"
                                    ".map(r => [r.dataset.method, r.cells[1].textContent, r.cells[arguments[0]].getAttribute('data-v')])", col)
        head = lambda name: b.find_element(By.XPATH, f"//table[@id='episodes']/thead/tr/th[text()='{name}']")
        start = visible(5)
        # SPL and nDTW are percentages in the episodes table, as in the methods table
        for col, key in ((4, 'SPL'), (6, 'nDTW')):
            assert sorted(float(v) for _, _, v in visible(col)) == pytest.approx(sorted(100 * r[key] for rs in recs.values() for r in rs))
        assert [m for m, _, _ in start] == ['forward'] * len(recs['forward']) + ['gt'] * len(recs['gt'])   # methods by file name
        # sort by NE: ascending, then descending on a second click; the order is the records' NE order
        head('NE m').click()
        ne = [float(v) for _, _, v in visible(5)]
        want = sorted(r['NE'] for rs in recs.values() for r in rs)
        assert ne == pytest.approx(want) and ne != [float(v) for _, _, v in start]
        assert head('NE m').get_attribute('aria-sort') == 'ascending'
        head('NE m').click()
        assert [float(v) for _, _, v in visible(5)] == pytest.approx(want[::-1])
        # steps sort as numbers (9 before 10), not as text
        head('steps').click()
        steps = [float(v) for _, _, v in visible(8)]
        assert steps == sorted(steps) and steps == sorted(float(r['steps']) for rs in recs.values() for r in rs)
        # filters: method, then outcome, then text; the count follows
        Select(b.find_element(By.ID, 'f-method')).select_by_value('forward')
        assert {m for m, _, _ in visible(3)} == {'forward'} and len(visible(3)) == len(recs['forward'])
        assert b.find_element(By.ID, 'shown').text == str(len(recs['forward']))
        Select(b.find_element(By.ID, 'f-method')).select_by_value('')
        Select(b.find_element(By.ID, 'f-outcome')).select_by_value('success')
        assert {m for m, _, _ in visible(3)} == {'gt'} and {v for _, _, v in visible(3)} == {'1.0'}
        Select(b.find_element(By.ID, 'f-outcome')).select_by_value('')
        eid = recs['gt'][2]['episode_id']
        b.find_element(By.ID, 'f-text').send_keys(eid)
        assert {(m, e) for m, e, _ in visible(3)} >= {('gt', eid), ('forward', eid)} and all(eid in e for _, e, _ in visible(3))
        # the paired comparison: gt → forward first, as asked; every success of gt is a success→failure of forward
        sec = b.find_element(By.CSS_SELECTOR, 'section.pair:not([hidden])')
        assert 'gt → forward' in Select(b.find_element(By.ID, 'pair')).first_selected_option.text
        changes = [td.text for td in sec.find_elements(By.CSS_SELECTOR, 'table.paired tbody td:nth-child(5)')]
        assert changes and set(changes) == {'success→failure'}
        # a video link plays its video in the page's player, at the video's size
        b.find_element(By.ID, 'f-text').clear(); b.execute_script("document.getElementById('f-text').dispatchEvent(new Event('input'))")
        b.find_element(By.CSS_SELECTOR, '#episodes a.vid').click()
        assert b.find_element(By.ID, 'player').is_displayed()
        WebDriverWait(b, 20).until(lambda x: x.execute_script("return document.querySelector('#player video').readyState") >= 1)
        assert b.execute_script("var v = document.querySelector('#player video'); return [v.videoWidth, v.videoHeight]") == list(FRAME_SIZE)
        errors = [e for e in b.get_log('browser') if e['level'] == 'SEVERE']
        assert not errors, errors
    finally:
        b.quit()
