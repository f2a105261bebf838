"""Shared fixtures. The real-data conformance files live outside the repository (../shared/data, never copied in);
point ROUTE2STEP_CONFORMANCE_DATA at another copy (e.g. your own download) to use those. Tests that need them take the
`shared_data` fixture and skip, saying so, where they are not found; everything else needs only the embedded world.

With ROUTE2STEP_NO_SKIP=1 (as `.ci/run` sets it) a skipped test fails the run instead: CI runs every test."""
import os
from pathlib import Path

import pytest

from route2step.core import load_hypothesis_profile

REPO = Path(__file__).resolve().parent.parent
load_hypothesis_profile()                                   # derandomized: the same examples on every run


def conformance_dir() -> Path:
    return Path(os.environ.get('ROUTE2STEP_CONFORMANCE_DATA') or (REPO.parent / 'shared' / 'data')).resolve()


def no_skip() -> bool:
    return os.environ.get('ROUTE2STEP_NO_SKIP', '').strip() not in ('', '0')


@pytest.fixture(scope='session')
def shared_data() -> Path:
    d = conformance_dir()
    if not (d / 'r2r_vlnce' / 'val_unseen' / 'val_unseen.json.gz').exists():
        pytest.skip(f"real conformance data not found at {d} (set ROUTE2STEP_CONFORMANCE_DATA to a folder with "
                    "r2r_vlnce/val_unseen/ and fgr2r/ as in ../shared/data/README.md)")
    return d


@pytest.fixture(scope='session')
def repo() -> Path:
    return REPO


def pytest_terminal_summary(terminalreporter, exitstatus, config):
    skipped = terminalreporter.stats.get('skipped', [])
    if skipped and no_skip():
        terminalreporter.write_sep('=', f'ROUTE2STEP_NO_SKIP: {len(skipped)} test(s) skipped, which fails this run', red=True)
        for r in skipped:
            reason = r.longrepr[2] if isinstance(r.longrepr, tuple) else str(r.longrepr)
            terminalreporter.write_line(f'  {r.nodeid}: {reason}')


def pytest_sessionfinish(session, exitstatus):
    rep = session.config.pluginmanager.get_plugin('terminalreporter')
    if no_skip() and rep is not None and rep.stats.get('skipped') and exitstatus == 0:
        session.exitstatus = 1
