"""Benchmark of the recurrent backbone (issue: reproduce in 30 minutes). Writes results/bench/recurrent.json.

  train_<module>_states_per_s_per_core      training throughput of MIA- and MAG-shaped batches (the embedded profile's sizes:
                                            hidden 256, MIA 16 episodes of ~48 states, MAG 64 steps of ~14), one thread, bf16
                                            autocast with the GRUs in fp32 (`_fp32`: without autocast)
  eval_steps_per_s_lockstep_<n>             episode-steps per second of the Route2Step agent (MIA + MAG) on embedded val_unseen,
                                            n episodes side by side in one process (1: one after the other), one thread
  rollout_steps_per_s_lockstep_<n>          the corrective rollouts' env steps per second on train episodes, the same way
The models are the embedded run's checkpoints when they have been trained (runs/embedded/models/{mia,mag}/final), else
freshly initialised ones of the same sizes (throughput does not depend on the weights). `--before DIR` adds the same
measurements of the code at DIR (a checkout of an earlier commit with its .venv, e.g. d101329), run with its own Python.
Run: make bench, or python bench/recurrent.py [--episodes 32] [--before ../before]."""
import argparse, json, subprocess, sys, tempfile, time
from functools import partial
from pathlib import Path

import numpy as np


def train_throughput(kind: str, bf16: bool, steps: int = 8) -> float:
    import torch
    from route2step.modules.recurrent import RecurrentConfig, RecurrentSettings, build_recurrent, sequence_set, make_batch, batch_loss
    torch.set_num_threads(1)
    vocab = tuple(['<pad>', '<unk>'] + [f'w{i}' for i in range(300)])
    net = build_recurrent(RecurrentConfig(kind, vocab, hidden=256))
    rng = np.random.default_rng(0)
    B, lens = (64, rng.integers(6, 22, 64)) if kind == 'mag' else (16, rng.integers(30, 70, 16))
    runs = [{'scene_id': 's', 'episode_id': str(i), 'instruction': 'w1 w2. w3 w4.', 'text': ' '.join(f'w{j}' for j in rng.integers(0, 300, 20)),
             'source': 'x', 'poses': np.zeros((n, 4)), 'actions': rng.integers(0, 4, n), 'pointers': rng.integers(0, 2, n) if kind != 'mag' else None,
             'recovering_labels': rng.integers(0, 2, n) if kind != 'mag' else None} for i, n in enumerate(lens)]
    S = sequence_set(kind, runs)
    feats = rng.normal(size=(S.n_states, 12, 64)).astype(np.float16)
    opt = torch.optim.AdamW([p for p in net.parameters() if p.requires_grad], 1e-3)
    b = make_batch(net.c, S, np.arange(len(S)), np.arange(S.n_states))
    t = 0.0
    for i in range(steps + 2):
        t0 = time.perf_counter()
        with torch.autocast('cpu', dtype=torch.bfloat16, enabled=bf16):
            loss, _ = batch_loss(net, b, feats, RecurrentSettings())
        opt.zero_grad(); loss.backward(); opt.step()
        if i >= 2: t += time.perf_counter() - t0
    return S.n_states * steps / t


def agent_throughput(root: Path, episodes: int, lockstep: int, rollouts: bool) -> tuple[float, int, float]:
    import torch
    torch.set_num_threads(1)
    from route2step.pipeline.profile import load_profile
    from route2step.pipeline.sources import split_and_alignments, model_env_factory
    from route2step.navigation.variants import pick_episodes
    from route2step.navigation.evaluate import evaluate
    from route2step.navigation.agent import Route2StepAgent
    from route2step.navigation.rollouts import RolloutConfig, collect_rollouts
    from route2step.modules.recurrent import RecurrentConfig, build_recurrent, build_vocab, RECURRENT_MODULES, load_module, save_recurrent
    cfg = load_profile('embedded', root)
    sp, al = split_and_alignments(root, cfg, 'train' if rollouts else 'val_unseen')
    eps = pick_episodes([e for e in sp.episodes if e.episode_id in al], episodes)
    models = root / 'runs' / 'embedded' / 'models'
    tmp = Path(tempfile.mkdtemp())
    def module(kind):
        p = models / kind / 'final'
        if not (p / 'config.json').exists():
            p = save_recurrent(build_recurrent(RecurrentConfig(kind, tuple(build_vocab([e.instruction_text for e in sp.episodes])), hidden=256)), tmp / kind)
        return load_module(p, kind)
    make_env = model_env_factory(root, cfg)
    env = make_env(); env.reset(options={'episode': eps[0]}); env.close()          # the scene grids: built before the clock starts
    t0 = time.perf_counter()
    if rollouts:
        recs = collect_rollouts(make_env, module('mag'), eps, sp.trajectories, al, tmp / 'r.jsonl', RolloutConfig(patience=8),
                                lockstep=lockstep, progress=False)
        steps = sum(len(r['poses']) - 1 + sum(a['steps'] for s in r['segment_log'] for a in s['attempts'] if not a['accepted'])
                    for r in recs)
    else:
        mia, mag = module('mia'), module('mag')
        recs = evaluate(make_env, lambda: Route2StepAgent(mia, mag), eps, tmp / 'e.jsonl', max_steps=120, progress=False, lockstep=lockstep)
        steps = sum(r['steps'] for r in recs)
    secs = time.perf_counter() - t0
    return steps / secs, steps, secs


def measure(root: Path, episodes: int) -> dict:
    fig = {}
    for kind in ('mia', 'mag'):
        fig[f'train_{kind}_states_per_s_per_core'] = train_throughput(kind, True)
        fig[f'train_{kind}_states_per_s_per_core_fp32'] = train_throughput(kind, False)
    for n in (1, 16):
        r, steps, secs = agent_throughput(root, episodes, n, False)
        fig[f'eval_steps_per_s_lockstep_{n}'], fig[f'eval_steps_lockstep_{n}'] = r, steps
        r, steps, secs = agent_throughput(root, max(4, episodes // 4), n, True)
        fig[f'rollout_steps_per_s_lockstep_{n}'], fig[f'rollout_steps_lockstep_{n}'] = r, steps
    return fig


BEFORE = r'''
import json, sys, time, tempfile, numpy as np, torch
from pathlib import Path
from functools import partial
torch.set_num_threads(1)
root, episodes = Path(sys.argv[1]), int(sys.argv[2])
from route2step.modules import recurrent as R
out = {}
vocab = tuple(['<pad>', '<unk>'] + [f'w{i}' for i in range(300)])
rng = np.random.default_rng(0)
class Frames:
    size = (64, 48)
    def render(self, scene, pose): return rng.integers(0, 256, (48, 64, 3), dtype=np.uint8)
for kind in ('mia', 'mag'):
    net = R.build_recurrent(R.RecurrentConfig(kind, vocab, 64, 48, hidden=256))
    B, lens = (64, rng.integers(6, 22, 64)) if kind == 'mag' else (16, rng.integers(30, 70, 16))
    seqs = [R.StepSequence('s', 'w1 w2. w3 w4.', ' '.join(f'w{j}' for j in rng.integers(0, 300, 20)),
                           [{'position': [0.25 * t + 100 * i, 0, 0], 'heading': 0.0} for t in range(n)], [-1] * n, [0] * n,
                           list(rng.integers(0, 4, n)), list(rng.integers(0, 2, n)) if kind == 'mia' else [], list(rng.integers(0, 2, n)) if kind == 'mia' else [],
                           key=str(i), episode_id=str(i)) for i, n in enumerate(lens)]
    bank = R.FrameBank(seqs, Frames())
    opt = torch.optim.AdamW(net.parameters(), 1e-3)
    b = R.make_batch(net.c, seqs, bank.index)
    t = 0.0
    for i in range(10):
        t0 = time.perf_counter(); loss, _ = R.batch_loss(net, b, bank.frames); opt.zero_grad(); loss.backward(); opt.step()
        if i >= 2: t += time.perf_counter() - t0
    out[f'train_{kind}_states_per_s_per_core'] = sum(len(q) for q in seqs) * 8 / t
from route2step.pipeline.profile import load_profile
from route2step.pipeline.sources import split_and_alignments, model_env_factory
from route2step.navigation.variants import pick_episodes
from route2step.navigation.evaluate import evaluate
from route2step.navigation.agent import Route2StepAgent
cfg = load_profile('embedded', root)
sp, al = split_and_alignments(root, cfg, 'val_unseen')
eps = pick_episodes(sp.episodes, episodes)
tmp = Path(tempfile.mkdtemp())
nets = {k: R.save_recurrent(R.build_recurrent(R.RecurrentConfig(k, tuple(R.build_vocab([e.instruction_text for e in sp.episodes])), 64, 48, hidden=256)), tmp / k) for k in ('mia', 'mag')}
make_env = model_env_factory(root, cfg)
env = make_env(); env.reset(options={'episode': eps[0]}); env.close()
t0 = time.perf_counter()
recs = evaluate(make_env, lambda: Route2StepAgent(R.load_module(nets['mia'], 'mia'), R.load_module(nets['mag'], 'mag')), eps, tmp / 'e.jsonl',
                max_steps=120, progress=False)
out['eval_steps_per_s_lockstep_1'] = sum(r['steps'] for r in recs) / (time.perf_counter() - t0)
out['eval_steps_lockstep_1'] = sum(r['steps'] for r in recs)
print(json.dumps(out))
'''


if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--episodes', type=int, default=32)
    ap.add_argument('--before', help='a checkout of an earlier commit of this repository (with its .venv) to measure the same way')
    args = ap.parse_args()
    from route2step.provenance import find_repo_root, write_bench
    root = find_repo_root(Path(__file__).parent)
    world = root / 'runs' / 'embedded' / 'world'
    if not (world / 'world.json').exists():
        from route2step.world.worlds import build_world
        build_world(world, 'embedded', 0, progress=False)
    fig = {'episodes': args.episodes, **measure(root, args.episodes)}
    if args.before:
        b = Path(args.before).resolve()
        commit = subprocess.run(['git', 'rev-parse', 'HEAD'], cwd=b, capture_output=True, text=True).stdout.strip()
        r = subprocess.run([str(b / '.venv' / 'bin' / 'python'), '-c', BEFORE, str(b), str(args.episodes)], cwd=b, capture_output=True, text=True)
        if r.returncode != 0: sys.exit(f"bench/recurrent.py --before {b}: {r.stderr[-2000:]}")
        fig['before'] = {'commit': commit, **json.loads(r.stdout.strip().splitlines()[-1])}
    print(json.dumps(fig, indent=1))
    write_bench('recurrent', fig, goals={'eval_steps_per_s_lockstep_16': 'at least 2.5x the sequential path of the code before (issue 46)'})
