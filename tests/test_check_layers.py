"""tools/check_layers.py, the check `make test` runs for the layering of settings: a function below pipeline/ that takes the
profile, a profile_settings call outside pipeline/ and the CLI, or a file over 700 lines fails it unless the baseline
lists it, and the baseline can only shrink."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / 'tools' / 'check_layers.py'


def run(*args):
    return subprocess.run([sys.executable, str(TOOL), *map(str, args)], cwd=ROOT, capture_output=True, text=True)


def package(tmp_path, files: dict) -> Path:
    pkg = tmp_path / 'pkg'
    for rel, text in files.items():
        (pkg / rel).parent.mkdir(parents=True, exist_ok=True)
        (pkg / rel).write_text(text)
    return pkg


def test_the_repository_passes_against_its_baseline():
    r = run()
    assert r.returncode == 0, r.stderr
    counts = json.loads((ROOT / 'tools' / 'check_layers_baseline.json').read_text())['counts']
    assert f"{counts['profile_parameters']} function(s) below pipeline/ take the profile" in r.stdout
    assert counts['long_files'] == 0                              # no file of route2step/ is over 700 lines


def test_each_kind_of_finding_fails_and_names_file_line_and_function(tmp_path):
    pkg = package(tmp_path, {
        'alignment/a.py': 'def split_files(root, cfg, split):\n    return root\n',
        'navigation/b.py': 'from x import Profile\n\ndef f(root, p: "Profile"):\n    return p\n\ndef g(s):\n    return profile_settings(s).sft\n',
        'navigation/c.py': 'def h(x):\n    from ..pipeline.stages import run_x\n    return run_x\n',                   # up into the stages
        'world/d.py': 'from route2step.pipeline import sources\nfrom ..layout import RunLayout\n',
        'pipeline/stages.py': 'def run_x(root, cfg):\n    return profile_settings(cfg)\n',       # the stages may
        'cli.py': 'def main(cfg):\n    return profile.profile_settings(cfg)\n',                 # and the CLI
        'world/long.py': 'x = 1\n' * 701,
        '_modidx.py': 'd = {}\n' * 800})                                                        # generated: exempt
    r = run('--package', pkg, '--baseline', tmp_path / 'none.json')
    assert r.returncode == 1
    err = r.stderr.splitlines()
    assert '  pkg/alignment/a.py:1 split_files: takes the profile (a `cfg` / `Profile` parameter) below pipeline/' in err
    assert '  pkg/navigation/b.py:3 f: takes the profile (a `cfg` / `Profile` parameter) below pipeline/' in err
    assert '  pkg/navigation/b.py:6 g: calls profile.profile_settings outside pipeline/ and the CLI' in err
    assert '  pkg/navigation/c.py:1 h: imports route2step.pipeline from below it' in err
    assert '  pkg/world/d.py <module>: imports route2step.pipeline from below it' in err
    assert '  pkg/world/long.py (701 lines, the limit is 700): is over 700 lines' in err
    assert len(err) == 6, err
    assert '2 function(s) below pipeline/ take the profile, 1 profile_settings call(s) outside pipeline/ and the CLI, 2 import(s) of pipeline/' in r.stdout


def test_the_baseline_admits_what_it_lists_and_only_shrinks(tmp_path):
    pkg = package(tmp_path, {'alignment/a.py': 'def split_files(root, cfg, split):\n    return root\n\ndef other(cfg):\n    return 1\n'})
    base = tmp_path / 'baseline.json'
    assert run('--package', pkg, '--baseline', base, '--write').returncode == 0
    assert json.loads(base.read_text())['profile_parameters'] == ['alignment/a.py:other', 'alignment/a.py:split_files']
    assert run('--package', pkg, '--baseline', base).returncode == 0
    assert run('--package', pkg, '--baseline', base, '--strict').returncode == 1       # the gate: nothing at all
    (pkg / 'alignment/a.py').write_text('def split_files(root, cfg, split):\n    return root\n\ndef added(x, cfg=None):\n    return 1\n')
    r = run('--package', pkg, '--baseline', base)
    assert r.returncode == 1 and 'pkg/alignment/a.py:4 added: takes the profile' in r.stderr
    assert 'lists alignment/a.py:other, which is no longer found' in r.stderr
    r = run('--package', pkg, '--baseline', base, '--write')                              # a new one: not written
    assert r.returncode == 1 and 'the baseline may only shrink' in r.stderr
    (pkg / 'alignment/a.py').write_text('def split_files(root, cfg, split):\n    return root\n')
    assert run('--package', pkg, '--baseline', base, '--write').returncode == 0
    assert json.loads(base.read_text())['counts']['profile_parameters'] == 1
