"""Episode videos and the run report as a user meets them: `route2step video` and `route2step report` on a smoke world's
records, the videos decoded frame by frame, the page parsed with every link resolved, and the page loaded in a
headless Chromium (Debian's `chromium` + `chromium-driver`, driven by selenium) where sorting, filtering, the paired
comparison and the video player are used as a reader would. The browser test skips, saying why, where no browser is
installed; `.ci/run` installs one."""
from markupsafe import escape
import json
import os
import re
import zipfile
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
from route2step.navigation.video import video_info, frame_size
from route2step.layout import note_run_profile
from route2step.pipeline.profile import run_layout
from route2step.pipeline.profile import load_profile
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


def instructions(d):
    return {e.episode_id: e.instruction_text for e in load_split(d / 'world/datasets/R2R_embedded/val_unseen/val_unseen.json.gz').episodes}


def test_video_of_one_episode(smoke_run):
    d, prof = smoke_run
    rec = read_records(d / 'run/eval/forward.jsonl')[1]
    assert rec['instruction'] == instructions(d)[rec['episode_id']]          # a record says what the agent was asked
    r = run('video', str(d / 'run/eval/forward.jsonl'), '--episode', rec['episode_id'], '--profile', str(prof), '--split', 'val_unseen')
    assert r.returncode == 0, r.stderr
    assert 'warning' not in r.stderr                                       # the profile's run folder holds the records
    v = d / 'run/videos/forward' / f"{rec['episode_id']}.mp4"
    assert v.is_file() and str(v.relative_to(d)) in r.stdout.replace(str(d) + '/', '')
    info = video_info(v)
    # one frame per step (+ the start), each with the band that holds the whole instruction
    assert (info['frames'], info['width'], info['height']) == (len(rec['positions']), *frame_size(rec['instruction']))
    assert json.loads(v.with_suffix('.json').read_text())['instruction'] == rec['instruction']
    side = v.with_suffix('.json')                       # the episode's JSON beside it, readable as the video is (not 0600)
    assert side.is_file() and side.stat().st_mode & 0o777 == v.stat().st_mode & 0o777


def test_video_reads_the_profile_from_the_run_folder(smoke_run, tmp_path):
    "Without --profile the records' run folder names it (route2step-profile.json, written by the stages); a --profile that disagrees is said."
    d, prof = smoke_run
    rec = read_records(d / 'run/eval/gt.jsonl')[0]
    args = ('video', str(d / 'run/eval/gt.jsonl'), '--episode', rec['episode_id'], '--split', 'val_unseen')
    r = run(*args)                                   # no note yet, and no profile of configs/ has this run folder
    assert r.returncode == 2 and 'gt.jsonl: cannot tell which profile made these records' in r.stderr and '--profile' in r.stderr
    assert not (d / 'run/videos/gt').exists()
    c = load_profile(prof)
    note = note_run_profile(Path.cwd(), run_layout(Path.cwd(), c).run, c['profile'], c['_path'])
    assert json.loads(note.read_text())['profile'] == 't'
    r = run(*args)
    assert r.returncode == 0, r.stderr
    assert f"video: profile t (from {note})" in r.stderr and (d / f"run/videos/gt/{rec['episode_id']}.mp4").is_file()
    other = tmp_path / 'other.yaml'                  # a profile whose run folder is elsewhere: used, and the disagreement said
    other.write_text(prof.read_text().replace(f"run_dir: {d / 'run'}", f"run_dir: {tmp_path / 'elsewhere'}"))
    r = run(*args, '--profile', str(other))
    assert r.returncode == 0, r.stderr
    assert (f"warning: {d / 'run/eval/gt.jsonl'} is not in the run folder of profile t ({tmp_path / 'elsewhere'}); "
            f"they are in the run folder of profile t ({note})") in r.stderr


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
    r = run('report', str(d / 'run'), '--pair', 'gt', 'forward', '--bundle', str(d / 'bundle.zip'))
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
    for eid, ins in instructions(d).items():                                # each episode's whole instruction, in its rows
        cell = f'<td class="l instr" title="{escape(ins)}">{escape(ins)}</td>'
        assert text.count(cell) == 2, (eid, ins)


def test_a_bundle_opens_anywhere_with_every_link_resolving(smoke_run, report, tmp_path):
    "`report --bundle X.zip`: the page and the videos it links, relative inside; unpacked elsewhere it resolves and plays."
    d, _ = smoke_run
    with zipfile.ZipFile(d / 'bundle.zip') as z:
        names = z.namelist(); z.extractall(tmp_path / 'far/away')
    page = tmp_path / 'far/away/bundle/index.html'
    text = page.read_text()
    links = re.findall(r'class="vid" href="([^"]+)"', text)
    assert links and all(l.startswith('videos/') for l in links) and check_page(page) == []
    assert sorted(n for n in names if n.endswith('.mp4')) == sorted({'bundle/' + l for l in links})
    assert all(video_info(page.parent / l)['frames'] > 0 for l in set(links))
    r = run('report', str(d / 'run'), '--bundle', str(d / 'run/eval'))        # a folder that is not a bundle is refused
    assert r.returncode == 2 and 'exists and is not a report bundle' in r.stderr
    b = _browser()
    try:
        b.get(page.as_uri())
        b.execute_script("document.querySelector('#episodes a.vid').click()")
        from selenium.webdriver.support.ui import WebDriverWait
        WebDriverWait(b, 20).until(lambda x: x.execute_script("return document.querySelector('#player video').readyState") >= 1)
        assert b.execute_script("return document.querySelector('#player video').videoWidth") == 512
    finally:
        b.quit()


def _browser():
    "The report's headless Chromium (run_report.headless_chromium); skipped, saying what to install, where there is none."
    from route2step.navigation.run_report import headless_chromium
    try: return headless_chromium(1280, 1000)
    except ImportError as e: pytest.skip(f"{e} (run `make venv`)")
    except FileNotFoundError as e: pytest.skip(f"{e}; .ci/run installs them")


def _overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def _luminance(rgb) -> float:
    c = [v / 255 for v in rgb[:3]]
    c = [v / 12.92 if v <= 0.04045 else ((v + 0.055) / 1.055) ** 2.4 for v in c]
    return 0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]


def _contrast(fg, bg) -> float:
    a, b = sorted((_luminance(fg), _luminance(bg)), reverse=True)
    return (a + 0.05) / (b + 0.05)


_GEOMETRY = """
function r(e){var q=e.getBoundingClientRect();return [q.left,q.top,q.right,q.bottom];}
function rgb(s){return s.match(/[0-9.]+/g).map(Number);}
function bg(e){for(;e;e=e.parentElement){var c=rgb(getComputedStyle(e).backgroundColor);if(c.length<4||c[3]>0)return c;}return [255,255,255];}
var pl=document.getElementById('player'),t=document.getElementById('player-title');
return {player:r(pl), video:r(pl.querySelector('video')), controls:r(document.getElementById('player-controls')),
        shown:r(document.getElementById('shown')), filters:r(document.querySelector('#episodes-h + .controls')),
        rows:Array.from(document.querySelectorAll('#episodes tbody tr')).filter(x=>!x.hidden&&x.id!=='player-row').map(r),
        title:t.textContent, color:rgb(getComputedStyle(t).color), background:bg(t),
        native_controls:pl.querySelector('video').controls, instruction:document.getElementById('player-instruction').textContent,
        frame:document.getElementById('player-frame').textContent};
"""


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
        first = b.find_element(By.CSS_SELECTOR, '#episodes a.vid')
        rec = {r['episode_id']: r for r in recs[first.get_attribute('data-title').split(' · ')[0]]}[first.get_attribute('data-title').split()[-1]]
        first.click()
        assert b.find_element(By.ID, 'player').is_displayed()
        WebDriverWait(b, 20).until(lambda x: x.execute_script("return document.querySelector('#player video').readyState") >= 1)
        assert b.execute_script("var v = document.querySelector('#player video'); return [v.videoWidth, v.videoHeight]") == list(frame_size(rec['instruction']))
        # the player is a row of its own: it covers no other row, the filters or the count; its title is readable (WCAG AA,
        # 4.5:1); its controls are below the video, not over the frame's text; it shows the whole instruction
        g = b.execute_script(_GEOMETRY)
        assert g['rows'] and not any(_overlap(g['player'], r) for r in g['rows'])
        assert not _overlap(g['player'], g['shown']) and not _overlap(g['player'], g['filters'])
        assert g['title'] == first.get_attribute('data-title') and _contrast(g['color'], g['background']) >= 4.5, (g['color'], g['background'])
        assert not g['native_controls'] and not _overlap(g['controls'], g['video']) and g['controls'][1] >= g['video'][3]
        assert g['instruction'] == 'Instruction: ' + rec['instruction']
        # the step buttons move one frame; the slider goes to a step; sorting closes the player
        b.execute_script("document.querySelector('#player video').pause()")
        b.execute_script("var s = document.getElementById('player-seek'); s.value = 2; s.dispatchEvent(new Event('input'))")
        WebDriverWait(b, 20).until(lambda x: x.execute_script(_GEOMETRY)['frame'] == f"step 2 / {len(rec['positions']) - 1}")
        b.find_element(By.ID, 'player-fwd').click()
        WebDriverWait(b, 20).until(lambda x: x.execute_script(_GEOMETRY)['frame'] == f"step 3 / {len(rec['positions']) - 1}")
        b.find_element(By.ID, 'player-back').click(); b.find_element(By.ID, 'player-back').click()
        WebDriverWait(b, 20).until(lambda x: x.execute_script(_GEOMETRY)['frame'] == f"step 1 / {len(rec['positions']) - 1}")
        head('steps').click()
        assert not b.find_element(By.ID, 'player').is_displayed() and not b.find_elements(By.ID, 'player-row')
        errors = [e for e in b.get_log('browser') if e['level'] == 'SEVERE']
        assert not errors, errors
    finally:
        b.quit()


def test_the_figure_tools_shoot_the_open_player_and_one_frame(smoke_run, report, tmp_path):
    "tools/screenshot_report.py with the player open at a step, and tools/video_frame.py: what results/figures/ holds."
    from PIL import Image
    d, _ = smoke_run
    tools = Path(__file__).resolve().parent.parent / 'tools'
    rec = read_records(d / 'run/eval/forward.jsonl')[0]
    shot = tmp_path / 'shot.png'
    r = subprocess.run([sys.executable, str(tools / 'screenshot_report.py'), str(report), str(shot), '--play', f"forward:{rec['episode_id']}",
                        '--step', '2', '--width', '1100', '--height', '900', '--top'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert Image.open(shot).size == (1100, 900)
    notes = json.loads(shot.with_name('shot.provenance.json').read_text())['notes']
    assert notes.endswith(f"the player open on forward · episode {rec['episode_id']}, step 2, from the top of the page")
    frame = tmp_path / 'frame.png'
    r = subprocess.run([sys.executable, str(tools / 'video_frame.py'), str(d / f"run/videos/forward/{rec['episode_id']}.mp4"), str(frame),
                        '--step', '1'], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert Image.open(frame).size == frame_size(rec['instruction']) and f"frame 1 of {len(rec['positions'])}" in r.stdout


def test_records_of_another_world_are_read_in_their_world(smoke_run, tmp_path):
    "`evaluate --world DIR` notes the world in <run_dir>/worlds/<name>/: its records are replayed in that world, not the profile's."
    from route2step.pipeline.stages import records_run_profile
    from route2step.pipeline.profile import run_layout
    d, prof = smoke_run
    build_world(tmp_path / 'w7', 'smoke', seed=7, progress=False)
    cfg = load_profile(prof)
    run = d / 'run/worlds/w7'
    note_run_profile(Path.cwd(), run_layout(Path.cwd(), cfg).run, cfg['profile'], cfg['_path'])
    note_run_profile(Path.cwd(), run, cfg['profile'], cfg['_path'], world=tmp_path / 'w7')
    got = records_run_profile(Path.cwd(), run / 'eval/unified.jsonl')
    assert Path(got['world']['out']) == (tmp_path / 'w7').resolve() and run_layout(Path.cwd(), got).run == run
    assert records_run_profile(Path.cwd(), d / 'run/eval/gt.jsonl')['world']['out'] == str(d / 'world')   # the profile's own run: its world
