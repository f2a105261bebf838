"""Paper notebooks run through papermill, with injected parameters honoured (the `parameters` tag survives
nbdev_clean), writing tables and figures with provenance into the profile's results folder."""
import json
import os
from pathlib import Path

import pandas as pd
import pytest

pm = pytest.importorskip('papermill')
REPO = Path(__file__).resolve().parent.parent


def test_every_paper_notebook_has_a_tagged_parameters_cell():
    for nb in sorted((REPO / 'nbs' / 'paper').glob('*.ipynb')):
        cells = json.loads(nb.read_text())['cells']
        tagged = [c for c in cells if 'parameters' in c.get('metadata', {}).get('tags', [])]
        assert len(tagged) == 1, f"{nb.name}: needs exactly one cell tagged 'parameters'"
        assert 'profile' in ''.join(tagged[0]['source'])


def test_dataset_statistics_notebook_smoke(shared_data, tmp_path):
    out = REPO / 'runs' / 'smoke' / 'results'
    for f in ('tables/dataset_statistics.csv', 'tables/dataset_statistics.provenance.json', 'figures/dataset_distributions.png'):
        if (out / f).exists(): (out / f).unlink()
    pm.execute_notebook(str(REPO / 'nbs/paper/dataset_statistics.ipynb'), str(tmp_path / 'executed.ipynb'),
                        parameters={'profile': 'smoke', 'repo_root': str(REPO)}, cwd=str(REPO / 'nbs/paper'),
                        kernel_name='python3', progress_bar=False)
    df = pd.read_csv(out / 'tables/dataset_statistics.csv')
    row = df[(df.dataset == 'r2r_vlnce') & (df.split == 'val_unseen')].iloc[0]
    assert (row.episodes, row.scenes, row.gt_trajectories, row.annotated) == (1839, 11, 1839, 1839)
    prov = json.loads((out / 'tables/dataset_statistics.provenance.json').read_text())
    assert prov['profile'] == 'smoke'                       # the injected parameter, not the notebook's default
    assert any(i['path'].endswith('val_unseen_gt.json.gz') and len(i['sha256']) == 64 for i in prov['inputs'])
    assert not any(os.path.isabs(i['path']) for i in prov['inputs'] + prov['outputs'])
    assert (out / 'figures/dataset_distributions.png').stat().st_size > 1000


def test_embedded_world_notebook_smoke(tmp_path):
    pytest.importorskip('panda3d')
    import subprocess, sys
    exe = str(Path(sys.executable).with_name('route2step'))
    assert subprocess.run([exe, 'world', '--profile', 'smoke', '--quiet'], cwd=REPO, capture_output=True).returncode == 0
    out = REPO / 'runs' / 'smoke' / 'results'
    pm.execute_notebook(str(REPO / 'nbs/paper/embedded_world.ipynb'), str(tmp_path / 'executed.ipynb'),
                        parameters={'profile': 'smoke', 'repo_root': str(REPO)}, cwd=str(REPO / 'nbs/paper'),
                        kernel_name='python3', progress_bar=False)
    df = pd.read_csv(out / 'tables/embedded_world_statistics.csv')
    assert list(df.split) == ['train', 'val_seen', 'val_unseen'] and (df.episodes > 0).all()
    assert json.loads((out / 'tables/embedded_world_statistics.provenance.json').read_text())['profile'] == 'smoke'
    for f in ('embedded_world_episode.png', 'embedded_world_topdown.png'):
        assert (out / 'figures' / f).stat().st_size > 10_000
