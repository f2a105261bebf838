"""`pip install .` works with the base requirements only, and importing the package pulls in no heavy extra."""
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parent.parent
HEAVY = ('torch', 'transformers', 'peft', 'open_clip', 'panda3d', 'trimesh', 'embreex', 'habitat_sim', 'papermill',
         'sentence_transformers', 'nbdev', 'fastcore', 'scipy')


# the modules that are an extra's own code (an nn.Module's definition), each imported only where that code is used
EXTRA_MODULES = {'route2step.modules.cma': 'torch'}


def test_importing_every_module_loads_no_heavy_dependency():
    code = textwrap.dedent(f"""
        import importlib, pkgutil, sys, route2step
        for m in pkgutil.walk_packages(route2step.__path__, 'route2step.'):     # the subpackages' modules too
            if m.name not in {sorted(EXTRA_MODULES)!r}: importlib.import_module(m.name)
        print(','.join(sorted(h for h in {HEAVY!r} if h in sys.modules)))
    """)
    out = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == '', f"importing route2step loads heavy packages: {out}"


def test_pip_install_into_a_fresh_venv(tmp_path):
    venv = tmp_path / 'venv'
    subprocess.run([sys.executable, '-m', 'venv', str(venv)], check=True)
    py = venv / 'bin' / 'python'
    r = subprocess.run([str(py), '-m', 'pip', 'install', '--quiet', '--disable-pip-version-check',
                        '-c', str(REPO / 'requirements' / 'known-good.txt'), str(REPO)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    code = "import route2step.cli, route2step.data, route2step.metrics, route2step.catalog, route2step.manifests; print(route2step.__version__)"
    r = subprocess.run([str(py), '-c', code], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    r = subprocess.run([str(venv / 'bin' / 'route2step'), '--help'], capture_output=True, text=True, cwd=tmp_path)
    assert r.returncode == 0 and 'reproduce' in r.stdout
    # the notebooks are not needed at run time: the installed package holds every exported module
    site = subprocess.run([str(py), '-c', 'import route2step, os; print(os.path.dirname(route2step.__file__))'],
                          capture_output=True, text=True, cwd=tmp_path).stdout.strip()
    assert Path(site, 'core.py').exists() and not site.startswith(str(REPO))
