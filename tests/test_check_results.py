"""tools/check_results.py, the check `make test` runs over results/: it fails on a machine's path and on a record made
from uncommitted code or from a commit outside this history, and passes on a clean record."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / 'tools' / 'check_results.py'


def run(*args):
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], cwd=ROOT, capture_output=True, text=True)


def head():
    return subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=ROOT, capture_output=True, text=True).stdout.strip()


def test_a_clean_record_passes(tmp_path):
    (tmp_path / 'a.provenance.json').write_text(json.dumps({'code': {'git_commit': head(), 'git_dirty': False},
                                                            'inputs': [{'path': 'runs/x/world/a.json.gz'}]}))
    (tmp_path / 'a.md').write_text('| SR |\n| 3.5 m/s |\nlooked for data/datasets (see https://example.org/work/x)\n')
    r = run(tmp_path)
    assert r.returncode == 0 and 'results ok: 2 files' in r.stdout, r.stderr


def test_a_machine_path_fails_and_names_the_file(tmp_path):
    (tmp_path / 't.md').write_text(f'looked for {ROOT}/data/datasets and /home/someone/x.json\n')
    r = run(tmp_path)
    assert r.returncode == 1 and 't.md: holds the absolute path' in r.stderr
    assert f"'{ROOT}/data/datasets'" in r.stderr and "'/home/someone/x.json'" in r.stderr


def test_an_unclean_or_foreign_commit_fails(tmp_path):
    (tmp_path / 'dirty.json').write_text(json.dumps({'figures': {}, 'code': {'git_commit': head(), 'git_dirty': True}}))
    (tmp_path / 'foreign.json').write_text(json.dumps({'rows': [{'code': {'git_commit': 'f' * 40, 'git_dirty': False}}]}))
    (tmp_path / 'none.json').write_text(json.dumps({'code': {'git_commit': None, 'git_dirty': None}}))
    r = run(tmp_path)
    assert r.returncode == 1
    assert 'dirty.json: code: made from' in r.stderr and 'uncommitted changes' in r.stderr
    assert 'foreign.json: rows[0].code.git_commit: ffffffffffff is not an ancestor of HEAD' in r.stderr
    assert 'none.json: code.git_commit: none recorded' in r.stderr
