"""Benchmark of the embedded simulator (issue: the embedded world). Writes results/bench/sim.json.

  steps_per_s_small / steps_per_s_224   step + render on one core at the default 128x96 and at 224x224
  house_build_s                         generating a house, writing its .glb and building its walkable grid
  geodesic_ms                           one geodesic query once the grid exists (the goal's field cached, as every
                                        consumer queries: the goal is fixed for an episode); geodesic_new_goal_ms is
                                        the first query for a new goal (one Dijkstra over the grid)
  expert_success_rate                   the expert follower ends within 1.0 m of the goal, over random start/goal pairs
                                        in generated houses (and, from world.json, over every route the world build tried)
  replay_exact_rate                     replaying each episode's gt actions in EmbeddedEnv reproduces its gt final position
Run: make bench, or python bench/sim.py [--world runs/embedded/world] [--pairs 400]."""
import argparse, json, math, os, sys, tempfile, time
os.environ.setdefault('OMP_NUM_THREADS', '1'); os.environ.setdefault('OPENBLAS_NUM_THREADS', '1')
from pathlib import Path

import numpy as np

from route2step.core import Pose, MOVE_FORWARD, TURN_LEFT, TURN_RIGHT
from route2step.data import load_split
from route2step.world.embedded import EmbeddedEnv
from route2step.world.houses import generate_house, write_house
from route2step.world import navgrid as ng
from route2step.provenance import find_repo_root, write_bench
from route2step.world.worlds import build_world, SPLITS

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument('--world', default=None, help='a built world (default: runs/embedded/world, built if missing)')
ap.add_argument('--pairs', type=int, default=400, help='random start/goal pairs for the expert success rate')
ap.add_argument('--steps', type=int, default=3000, help='env steps per speed measurement')
args = ap.parse_args()
root = find_repo_root(Path(__file__).parent)
world = Path(args.world) if args.world else root / 'runs' / 'embedded' / 'world'
if not (world / 'world.json').exists():
    print(f'building the embedded world into {world} ...', flush=True)
    build_world(world, 'embedded', 0, progress=False)
summary = json.loads((world / 'world.json').read_text())
scenes = world / 'scene_datasets'
fig = {}

# --- speed of step + render ------------------------------------------------------------------------
eps = load_split(world / 'datasets/R2R_embedded/val_unseen/val_unseen.json.gz').episodes
rng = np.random.default_rng(0)
pattern = [MOVE_FORWARD, MOVE_FORWARD, TURN_LEFT, MOVE_FORWARD, TURN_RIGHT, MOVE_FORWARD]
for name, (w, h) in {'small': (128, 96), '224': (224, 224)}.items():
    env = EmbeddedEnv(scenes, width=w, height=h)
    env.reset(options={'episode': eps[0]})
    n, t_total = 0, 0.0
    while n < args.steps:
        ep = eps[n // 250 % len(eps)]
        env.reset(options={'episode': ep})
        t0 = time.perf_counter()
        for k in range(250):
            obs, _, term, trunc, _ = env.step(pattern[k % len(pattern)])
            if term or trunc: break
        t_total += time.perf_counter() - t0; n += k + 1
    fig[f'steps_per_s_{name}'] = n / t_total
    env.close()
    print(f'steps/s at {w}x{h}: {fig[f"steps_per_s_{name}"]:.0f}', flush=True)

# --- house build -----------------------------------------------------------------------------------
times = []
with tempfile.TemporaryDirectory() as d:
    for s in range(6):
        t0 = time.perf_counter()
        glb = write_house(generate_house(1000 + s, stairs=s % 2 == 0), d)
        g = ng.build_navgrid(ng.load_mesh(glb))
        times.append(time.perf_counter() - t0)
fig['house_build_s'] = float(np.mean(times)); fig['house_build_s_max'] = float(np.max(times))

# --- geodesic queries and the expert ------------------------------------------------------------------
house_dirs = sorted((scenes / 'embedded').iterdir())
q_ms, new_ms, ok, tried = [], [], 0, 0
for hd in house_dirs[:10]:
    g = ng.build_navgrid(ng.load_mesh(hd / f'{hd.name}.glb'))
    comp = ng.largest_component(g)
    goals = ng.sample_nodes(g, 4, rng, comp)
    for goal in goals:
        g._fields.clear()
        t0 = time.perf_counter(); ng.geodesic_distance(g, goals[0] * 0 + ng.sample_nodes(g, 1, rng, comp)[0], goal); new_ms.append(1000 * (time.perf_counter() - t0))
        starts = ng.sample_nodes(g, 200, rng, comp)
        t0 = time.perf_counter()
        for s in starts: ng.geodesic_distance(g, s, goal)
        q_ms.append(1000 * (time.perf_counter() - t0) / len(starts))
    for s, goal in zip(ng.sample_nodes(g, args.pairs // 10, rng, comp), ng.sample_nodes(g, args.pairs // 10, rng, comp)):
        P, H, A = ng.follow(g, Pose(s, int(rng.integers(24)) * math.radians(15)), goal)
        tried += 1; ok += np.linalg.norm(P[-1] - goal) <= 1.0
fig['geodesic_ms'] = float(np.mean(q_ms)); fig['geodesic_new_goal_ms'] = float(np.mean(new_ms))
fig['expert_success_rate'] = ok / tried; fig['expert_pairs'] = tried
ex = summary.get('expert', {})
if ex.get('expert_runs'):
    fig['expert_success_rate_world_build'] = ex['expert_within_1m'] / ex['expert_runs']; fig['expert_runs_world_build'] = ex['expert_runs']

# --- replay of gt actions ----------------------------------------------------------------------------
env = EmbeddedEnv(scenes, render=False)
exact = total = 0
for split in SPLITS:
    sp = load_split(world / f'datasets/R2R_embedded/{split}/{split}.json.gz')
    for ep in sp.episodes:
        gt = sp.gt[ep.episode_id]
        env.reset(options={'episode': ep})
        for a in gt.actions[:-1]: obs, *_ = env.step(a)
        total += 1; exact += bool(np.allclose(env.pose.position, gt.locations[-1], atol=1e-9))
fig['replay_exact_rate'] = exact / total; fig['replay_episodes'] = total
env.close()

goals = {'steps_per_s_small': '>= 1000', 'steps_per_s_224': '>= 300', 'geodesic_ms': '< 1',
         'expert_success_rate': '>= 0.99', 'replay_exact_rate': '>= 0.999'}
path = write_bench('sim', fig, goals=goals, notes=f"world: {summary['preset']} seed {summary['seed']} ({summary['houses']} houses)")
print(path)
for k, v in fig.items(): print(f'  {k}: {v:.4g}' if isinstance(v, float) else f'  {k}: {v}')
