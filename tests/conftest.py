"""Shared fixtures. The real-data conformance files live outside the repository (../shared/data, never copied in);
point ROUTE2STEP_CONFORMANCE_DATA at another copy (e.g. your own download) to use those."""
import os
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent


def conformance_dir() -> Path:
    return Path(os.environ.get('ROUTE2STEP_CONFORMANCE_DATA') or (REPO.parent / 'shared' / 'data')).resolve()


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
