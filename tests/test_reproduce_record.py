"""`record_reproduce`, the record of a run's wall time and memory (`<results_dir>/bench/reproduce.json`), for each kind of
run it meets: a fresh run right after its install (the goal's figure: the run with its install), a fresh run on an
existing `.venv` (no such figure, and a note that says why), and a rerun (`reproduce_rerun.json`, its own goal). The
smoke run in test_paper_notebooks meets only one of them (its world is built by earlier tests), so each is pinned here."""
import json
import time

import pytest

import route2step.pipeline.reproduce as R

CFG = {'profile': 'p', 'results_dir': 'res', 'run_dir': 'runs/p'}
TIMINGS = {'world': 1.0, 'notebook x': 2.0}


def record(tmp_path, monkeypatch, install, fresh, total=100.0):
    monkeypatch.setattr(R, 'install_record', lambda: install)
    monkeypatch.setattr(R, 'calibration_workload', lambda: {'seconds': 0.5})
    path = R.record_reproduce(tmp_path, CFG, TIMINGS, total, fresh=fresh, lanes=2, tree_peak_mib=300.0)
    return path, json.loads(path.read_text())


def test_a_fresh_run_right_after_its_install_is_measured_with_it(tmp_path, monkeypatch):
    now = time.time()
    inst = {'seconds': 150, 'finished_epoch': now - 100.0 - 5, 'finished_utc': 'x'}   # ended 5 s before the run began
    path, b = record(tmp_path, monkeypatch, inst, fresh=True)
    f = b['figures']
    assert path == tmp_path / 'res' / 'bench' / 'reproduce.json'
    assert (f['fresh'], f['lanes'], f['total_seconds'], f['install_seconds'], f['install_in_this_run']) == (True, 2, 100.0, 150, True)
    assert f['total_with_install_seconds'] == 250.0 and f['goal_figure'] == 'total_with_install_seconds'
    assert 'goal_figure_note' not in f and list(b['goals']) == ['total_with_install_seconds']
    assert f['seconds'] == TIMINGS and f['peak_rss_mib'] >= 300.0 and f['calibration'] == {'seconds': 0.5}


def test_a_fresh_run_on_an_old_install_says_its_goal_figure_is_not_measured(tmp_path, monkeypatch):
    inst = {'seconds': 150, 'finished_epoch': time.time() - 100.0 - 3600, 'finished_utc': 'x'}   # an hour before the run
    _, b = record(tmp_path, monkeypatch, inst, fresh=True)
    f = b['figures']
    assert f['install_in_this_run'] is False and 'total_with_install_seconds' not in f
    assert f['goal_figure'] == 'total_with_install_seconds' and 'not measured' in f['goal_figure_note']
    _, b = record(tmp_path, monkeypatch, None, fresh=True)                  # no install record at all
    assert 'install_seconds' not in b['figures'] and 'not measured' in b['figures']['goal_figure_note']


def test_a_rerun_writes_its_own_record_and_goal(tmp_path, monkeypatch):
    path, b = record(tmp_path, monkeypatch, None, fresh=False)
    assert path.name == 'reproduce_rerun.json' and not (tmp_path / 'res' / 'bench' / 'reproduce.json').exists()
    assert b['figures']['fresh'] is False and 'goal_figure' not in b['figures'] and list(b['goals']) == ['total_seconds']
