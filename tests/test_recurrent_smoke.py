"""The recurrent backbone end to end on the smoke world (profile smoke_recurrent): the frame encoder, the expert-path
sequences, MIA, MAG and the unified policy with their on-policy rounds, the corrective rollouts (train and val_seen), every
correction checkpoint with two seeds and the replay-only twins, and every variant's evaluation, through the CLI as a user
runs it: the correction study in miniature. Needs only the embedded world (no ../shared/data). The tiny Qwen2.5-VL runs
the same chain in the smoke profile's tests (test_paper_notebooks), so `make test` trains and evaluates both backbones."""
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
    for d in ('models', 'eval', 'rollouts', 'sequences'): shutil.rmtree(RUN / d, ignore_errors=True)
    steps = [['world'], ['vision'], ['sequences'], ['train', '--module', 'mia'], ['train', '--module', 'mag'], ['train', '--module', 'unified'],
             ['rollouts'], ['rollouts', '--split', 'val_seen'], ['variants'], ['evaluate']]
    for s in steps:
        r = subprocess.run(CLI + s + ['--profile', 'smoke_recurrent', '--quiet'], cwd=ROOT, capture_output=True, text=True, timeout=900)
        assert r.returncode == 0, f"route2step {' '.join(s)}: {r.stderr[-3000:]}"
    return RUN


def test_every_checkpoint_is_recurrent_and_of_its_module(chain):
    from route2step.modules.recurrent import is_recurrent_checkpoint, load_module, RecurrentMAG, RecurrentMIA, RecurrentUnified
    from route2step.navigation.variants import CHECKPOINT_MODULES, SEEDED, seeded
    kinds = {'mia': 'mia', 'mag': 'mag', 'unified': 'unified', **CHECKPOINT_MODULES, **{seeded(c, 1): CHECKPOINT_MODULES[c] for c in SEEDED}}
    for name, kind in kinds.items():
        final = chain / 'models' / name / 'final'
        assert is_recurrent_checkpoint(final), final
        assert json.loads((final / 'config.json').read_text())['kind'] == kind
    assert isinstance(load_module(chain / 'models' / 'mag+A' / 'final', 'mag'), RecurrentMAG)
    assert isinstance(load_module(chain / 'models' / 'mia+S.s1' / 'final', 'mia'), RecurrentMIA)
    assert isinstance(load_module(chain / 'models' / 'unified+SG' / 'final', 'unified'), RecurrentUnified)
    with pytest.raises(ValueError, match=r"models/mia/final/config.json: a recurrent 'mia' checkpoint where a 'mag' one is needed"):
        load_module(chain / 'models' / 'mia' / 'final', 'mag')


def test_training_writes_curves_and_epochs(chain):
    h = json.loads((chain / 'models' / 'mag' / 'history.json').read_text())
    assert h['backbone'] == 'recurrent' and h['stage']['backbone'] == 'recurrent'
    assert h['steps'] == h['history'][-1]['step'] and h['epochs'] == 1.0      # budgeted in epochs (sft.mag.epochs)
    assert [r['step'] for r in h['history']] == list(range(1, h['steps'] + 1))   # logging_steps 1 in the smoke profile
    assert len(h['on_policy']['rounds']) == 1
    curves = chain / 'models' / 'mag' / 'curves.csv'
    assert curves.read_text().splitlines()[0] == 'step,epoch,loss,action_accuracy,pointer_accuracy,recovering_accuracy,learning_rate'
    assert any((chain / 'models' / 'mag' / 'tensorboard').glob('events.out.tfevents.*'))


def test_the_study_starts_every_row_from_one_initialisation(chain):
    """Every correction checkpoint is a fine-tune of its module's one expert-path checkpoint (the same weights for every row
    and seed), over that checkpoint's whole training set and the row's corrective set, for the same epochs at half its
    learning rate; the twins add no corrective state."""
    from route2step.modules.recurrent import load_sequences
    from route2step.navigation.variants import CHECKPOINTS, SEEDED, seeded
    from route2step.provenance import sha256_file
    inits = {m: sha256_file(chain / 'models' / m / 'final' / 'model.safetensors')[:16] for m in ('mia', 'mag', 'unified')}
    base_lr = {m: json.loads((chain / 'models' / m / 'history.json').read_text())['config']['learning_rate'] for m in inits}
    names = list(CHECKPOINTS) + [seeded(c, 1) for c in SEEDED]
    for name in names:
        h = json.loads((chain / 'models' / name / 'history.json').read_text())
        base = CHECKPOINTS[name.split('.s')[0]][0]
        assert h['key']['base_sha256'] == inits[base], name
        assert h['epochs'] == 1.0 and h['config']['epochs'] == 1.0, name            # variants.finetune.epochs, the same for every row
        assert h['config']['learning_rate'] == pytest.approx(0.5 * base_lr[base]), name
        replayed = load_sequences(chain / 'models' / base / 'sequences.npz').n_states
        assert h['replay_samples'] == replayed, name                                 # the initialisation's whole training set
        corrective = sum(load_sequences(chain / 'rollouts' / f'{k}.npz').n_states for k in CHECKPOINTS[name.split('.s')[0]][1])
        assert h['correction_samples'] == corrective and h['samples'] == replayed + corrective, name
    assert json.loads((chain / 'models' / 'mag+R' / 'history.json').read_text())['correction_samples'] == 0
    assert json.loads((chain / 'models' / 'mag+A.s1' / 'history.json').read_text())['key']['seed'] != \
        json.loads((chain / 'models' / 'mag+A' / 'history.json').read_text())['key']['seed']


def test_the_corrective_rollouts_follow_the_official_procedure(chain):
    """Chained segments, at most two attempts stopping at the first accepted one, an intervention exactly where both
    failed, on train episodes no on-policy round used; the account's counts are the sets' own."""
    from route2step.results import read_records
    from route2step.modules.recurrent import load_sequences
    recs = read_records(chain / 'rollouts' / 'rollouts.jsonl', key='rollout_id')
    acc = json.loads((chain / 'rollouts' / 'supervision_account.json').read_text())
    rounds = {r['episode_id'] for r in read_records(chain / 'models' / 'mag' / 'on_policy' / 'round1' / 'rollouts.jsonl')}
    assert rounds and not rounds & {r['episode_id'] for r in recs}                 # no episode of a round
    assert {r['pass'] for r in recs} == {0, 1} and acc['passes'] == 2
    for r in recs:
        log = r['segment_log']
        assert [s['k'] for s in log] == list(range(len(log)))
        for a, b in zip(log, log[1:]): assert b['start'] == a['end']                # chained: each segment from where the last ended
        for s in log:
            assert 1 <= len(s['attempts']) <= 2 and all(not a['accepted'] for a in s['attempts'][:-1])
            assert (s['intervention'] is None) == s['attempts'][-1]['accepted']
            assert all(a['seed'] is not None for a in s['attempts'])
        assert len(r['poses']) == len(r['labels']) == len(r['segments']) == len(r['actions'])
    for k in ('D_S', 'D_A', 'DAgger'):
        assert acc[k] == load_sequences(chain / 'rollouts' / f'{k}.npz').targets()
    assert acc['D_S'] == acc['trajectory_states'] and acc['DAgger'] == acc['D_S']   # every state a state target and a DAgger target
    assert acc['D_A'] == acc['recovering_states'] - sum(1 for r in recs if r['labels'][-1] == 'Recovering' and r['actions'][-1] < 0)


def test_every_variant_is_evaluated_on_every_episode_with_its_seeds(chain):
    from route2step.navigation.variants import VARIANTS, variant_runs
    runs = variant_runs(list(VARIANTS), 2)
    assert 'level_separated.s1' in runs and 'expert_path.s1' not in runs
    for v in runs:
        recs = [json.loads(l) for l in (chain / 'eval' / f'{v}.jsonl').read_text().splitlines() if l.strip()]
        assert len(recs) == 3, v
        assert all(r['steps'] >= 1 for r in recs), v
    det = json.loads((chain / 'eval' / 'recovering_detection.json').read_text())
    assert set(det) == {'mia', 'mia+S', 'mia+S.s1'} and all(d['states'] > 0 for d in det.values())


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


def test_the_smoke_numbers_are_the_pinned_ones(chain):
    """Every deterministic number of the run equals tests/golden/smoke_smoke_recurrent.json (a changed one is a reviewed diff:
    `python tools/smoke_golden.py --profile smoke_recurrent` rewrites the file and lists what changed)."""
    sys.path.insert(0, str(ROOT / 'tools'))
    from smoke_golden import values, diff
    pinned = json.loads((ROOT / 'tests' / 'golden' / 'smoke_smoke_recurrent.json').read_text())
    changed = diff(pinned, values(chain))
    assert not changed, "smoke values differ from tests/golden/smoke_smoke_recurrent.json:\n  " + "\n  ".join(changed[:40])
