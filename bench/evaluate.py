"""Benchmark of the evaluation runner (issue: agent, rollouts, evaluation). Writes results/bench/evaluate.json.

  w1_episodes_per_min / w2_episodes_per_min   episodes per minute with 1 and 2 worker processes
  w1_env_steps_per_s / w2_env_steps_per_s     environment steps (agent actions) per second, model calls included
  speedup_2_workers                           w2 / w1 episodes per minute
The agent is the Route2Step agent (MIA + MAG) on the Qwen2.5-VL backbone, the one of the smoke and paper profiles:
freshly initialised tiny models of the paper's architecture (throughput does not depend on the weights); frames 64x48,
150-step limit, val_unseen of the embedded world. The embedded profile's recurrent agent is measured by
bench/recurrent.py (results/bench/recurrent.json).
Run: make bench, or python bench/evaluate.py [--episodes 16]."""
import argparse, tempfile, time
from functools import partial
from pathlib import Path

from route2step.data import load_split
from route2step.world.embedded import EmbeddedEnv
from route2step.navigation.evaluate import evaluate
from route2step.provenance import find_repo_root, write_bench
from route2step.navigation.variants import pick_episodes
from route2step.world.worlds import build_world


def make_agent(mia_dir, mag_dir):
    import torch; torch.set_num_threads(1)
    from route2step.navigation.agent import Route2StepAgent
    from route2step.modules.interface import TEMPLATES
    from route2step.modules.models import LocalBackend, MIA, MAG
    t = TEMPLATES['compact']
    return Route2StepAgent(MIA(LocalBackend.from_path(mia_dir), t), MAG(LocalBackend.from_path(mag_dir), t))


if __name__ == '__main__':
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument('--episodes', type=int, default=16); ap.add_argument('--max-steps', type=int, default=150)
    args = ap.parse_args()
    root = find_repo_root(Path(__file__).parent)
    world = root / 'runs' / 'embedded' / 'world'
    if not (world / 'world.json').exists(): build_world(world, 'embedded', 0, progress=False)
    sp = load_split(world / 'datasets' / 'R2R_embedded' / 'val_unseen' / 'val_unseen.json.gz')
    eps = pick_episodes(sp.episodes, args.episodes)
    tmp = Path(tempfile.mkdtemp())
    from route2step.modules.models import build_tiny, save_checkpoint
    texts = [e.instruction_text for e in sp.episodes]
    mia, mag = (save_checkpoint(*build_tiny(texts, 'embedded', seed=s), tmp / n) for s, n in ((0, 'mia'), (1, 'mag')))
    kind = 'freshly initialised tiny Qwen2.5-VL models (the smoke / paper backbone)'
    make_env = partial(EmbeddedEnv, str(world / 'scene_datasets'), width=64, height=48)
    fig = {'episodes': len(eps), 'max_steps': args.max_steps, 'models': kind}
    for w in (1, 2):
        t0 = time.perf_counter()
        recs = evaluate(make_env, partial(make_agent, str(mia), str(mag)), eps, tmp / f'w{w}.jsonl', workers=w,
                        max_steps=args.max_steps, progress=False, shard=(0, 1))
        dt = time.perf_counter() - t0
        steps = sum(r['steps'] for r in recs)
        fig[f'w{w}_episodes_per_min'] = 60 * len(recs) / dt
        fig[f'w{w}_env_steps_per_s'] = steps / dt
        fig[f'w{w}_seconds'] = dt
        print(f"{w} worker(s): {fig[f'w{w}_episodes_per_min']:.1f} episodes/min, {fig[f'w{w}_env_steps_per_s']:.1f} env steps/s [{dt:.0f} s]", flush=True)
    fig['speedup_2_workers'] = fig['w2_episodes_per_min'] / fig['w1_episodes_per_min']
    print(write_bench('evaluate', fig, notes='Route2Step agent on the Qwen2.5-VL backbone (tiny MIA + MAG, freshly initialised), embedded world, 2 CPU cores, one torch thread per worker; the embedded recurrent agent: recurrent.json'))
