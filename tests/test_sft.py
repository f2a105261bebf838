"""Training from the command line: `route2step train` on the smoke profile, and the distributed path: two torchrun
processes over gloo on the CPU train one model together."""
import json
import os
import socket
import subprocess
import sys
from pathlib import Path

import pytest

pytest.importorskip('torch'); pytest.importorskip('transformers'); pytest.importorskip('panda3d')
REPO = Path(__file__).resolve().parent.parent
BIN = Path(sys.executable).parent


def free_port():
    s = socket.socket(); s.bind(('127.0.0.1', 0)); p = s.getsockname()[1]; s.close(); return p


@pytest.fixture(scope='module', autouse=True)
def smoke_world():
    assert subprocess.run([str(BIN / 'route2step'), 'world', '--profile', 'smoke', '--quiet'], cwd=REPO, capture_output=True).returncode == 0


def test_train_cli_writes_a_loadable_checkpoint(tmp_path):
    out = tmp_path / 'mia'
    r = subprocess.run([str(BIN / 'route2step'), 'train', '--profile', 'smoke', '--module', 'mia', '--max-steps', '2', '--out', str(out),
                        '--quiet'], cwd=REPO, capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-3000:]
    h = json.loads((out / 'history.json').read_text())
    assert h['world_size'] == 1 and h['counts']['frozen'] > 0 and h['counts']['trainable'] > 0
    from route2step.modules.models import load_local
    model, proc = load_local(out / 'final', device='cpu')
    assert model.config.model_type == 'qwen2_5_vl'
    samples = [json.loads(l) for l in (out / 'samples.jsonl').read_text().splitlines()]
    assert {s['module'] for s in samples} == {'mia'} and {s['source'] for s in samples} == {'expert', 'near-goal'}   # no off-path for MIA
    assert all(s['target'] == '[STOP]' for s in samples if s['source'] == 'near-goal')


def test_two_process_torchrun_over_gloo(tmp_path):
    out = tmp_path / 'ddp'
    cmd = [str(BIN / 'torchrun'), '--nproc_per_node', '2', '--master_port', str(free_port()), '-m', 'route2step.cli', 'train',
           '--profile', 'smoke', '--module', 'mag', '--max-steps', '2', '--ddp-backend', 'gloo', '--out', str(out), '--force', '--quiet']
    r = subprocess.run(cmd, cwd=REPO, capture_output=True, text=True, env={**os.environ, 'OMP_NUM_THREADS': '1'})
    assert r.returncode == 0, r.stderr[-3000:]
    h = json.loads((out / 'history.json').read_text())
    assert h['world_size'] == 2                                  # both ranks took part in every step
    assert [x['step'] for x in h['history'] if 'loss' in x] == [1, 2]
    assert (out / 'final' / 'model.safetensors').exists()
