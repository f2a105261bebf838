"""The recurrent backbone end to end on the smoke world (profile smoke_recurrent): train MIA, MAG and the unified policy,
collect the corrective rollouts, fine-tune every correction checkpoint and evaluate every variant, through the CLI as a
user runs it. Needs only the embedded world (no ../shared/data). The tiny Qwen2.5-VL runs the same chain in the smoke
profile's tests (test_paper_notebooks), so `make test` trains and evaluates both backbones."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
RUN = ROOT / 'runs' / 'smoke_recurrent'
CLI = [sys.executable, '-m', 'route2step.cli']


@pytest.fixture(scope='module')
def chain():
    shutil.rmtree(RUN / 'models', ignore_errors=True); shutil.rmtree(RUN / 'eval', ignore_errors=True)
    shutil.rmtree(RUN / 'rollouts', ignore_errors=True)
    steps = [['world'], ['train', '--module', 'mia'], ['train', '--module', 'mag'], ['train', '--module', 'unified'], ['rollouts'],
             ['variants'], ['evaluate']]
    for s in steps:
        r = subprocess.run(CLI + s + ['--profile', 'smoke_recurrent'] + (['--quiet'] if s[0] == 'train' else []), cwd=ROOT,
                           capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, f"route2step {' '.join(s)}: {r.stderr[-3000:]}"
    return RUN


def test_every_checkpoint_is_recurrent_and_of_its_module(chain):
    from route2step.modules.recurrent import is_recurrent_checkpoint, load_module, RecurrentMAG, RecurrentMIA, RecurrentUnified
    from route2step.navigation.variants import CHECKPOINT_MODULES
    kinds = {'mia': 'mia', 'mag': 'mag', 'unified': 'unified', **CHECKPOINT_MODULES}
    for name, kind in kinds.items():
        final = chain / 'models' / name / 'final'
        assert is_recurrent_checkpoint(final), final
        assert json.loads((final / 'config.json').read_text())['kind'] == kind
    assert isinstance(load_module(chain / 'models' / 'mag+A' / 'final', 'mag'), RecurrentMAG)
    assert isinstance(load_module(chain / 'models' / 'mia+S' / 'final', 'mia'), RecurrentMIA)
    assert isinstance(load_module(chain / 'models' / 'unified+SG' / 'final', 'unified'), RecurrentUnified)
    with pytest.raises(ValueError, match=r"models/mia/final/config.json: a recurrent 'mia' checkpoint where a 'mag' one is needed"):
        load_module(chain / 'models' / 'mia' / 'final', 'mag')


def test_training_writes_curves_and_steps(chain):
    h = json.loads((chain / 'models' / 'mag' / 'history.json').read_text())
    assert h['backbone'] == 'recurrent' and h['stage']['backbone'] == 'recurrent'
    steps = [r['step'] for r in h['history']]
    assert steps == list(range(1, h['config']['max_steps'] + 1))          # logging_steps 1 in the smoke profile
    assert len(h['on_policy']['rounds']) == 1
    curves = chain / 'models' / 'mag' / 'curves.csv'
    assert curves.read_text().splitlines()[0] == 'step,loss,accuracy,learning_rate'
    assert any((chain / 'models' / 'mag' / 'tensorboard').glob('events.out.tfevents.*'))


def test_every_variant_is_evaluated_on_every_episode(chain):
    from route2step.navigation.variants import VARIANTS
    for v in VARIANTS:
        recs = [json.loads(l) for l in (chain / 'eval' / f'{v}.jsonl').read_text().splitlines() if l.strip()]
        assert len(recs) == 3, v
        assert all(r['steps'] >= 1 for r in recs), v


def test_evaluate_on_a_freshly_generated_world(chain, tmp_path):
    own = chain / 'eval' / 'level_separated.jsonl'
    before = own.read_bytes()
    world = tmp_path / 'world_seed5'
    for cmd in (['world', '--preset', 'smoke', '--seed', '5', '--out', str(world), '--quiet'],
                ['evaluate', '--profile', 'smoke_recurrent', '--world', str(world), '--variant', 'level_separated', '--quiet']):
        r = subprocess.run(CLI + cmd, cwd=ROOT, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-3000:]
    recs = [json.loads(l) for l in (chain / 'worlds' / world.name / 'eval' / 'level_separated.jsonl').read_text().splitlines() if l.strip()]
    assert len(recs) == 3
    scenes = {r['scene_id'] for r in recs}
    assert all((world / 'scene_datasets' / s).exists() for s in scenes)           # the new world's houses
    assert own.read_bytes() == before                                              # the profile's own records untouched
    assert (chain / 'worlds' / world.name / 'models').resolve() == (chain / 'models').resolve()
