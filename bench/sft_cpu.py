"""Benchmark of tiny MIA and MAG SFT on the CPU (issues: MIA and MAG; embedded agents). Writes results/bench/sft_cpu.json.

Both training paths of the Qwen2.5-VL backbone (the smoke and paper profiles; the embedded profile trains the recurrent
one, bench/recurrent.py), in one run on one machine, with the same tiny model (the tiny size, 56x56 frames, 16 frames for
MIA and 8 for MAG, batch 32):
  <module>_pixels_samples_per_s     frames rendered, processed and put through the frozen vision tower at every step
                                    (the path without a feature store; random order)
  <module>_features_samples_per_s   the tower's features read from a `vision.FeatureStore` (filled before timing),
                                    only the merger and the language model run; length-bucketed batches
  <module>_speedup                  features / pixels
  <module>_*_step_s                 seconds per optimiser step
  feature_fill_s                    seconds to fill the store for the benchmark's samples (rendering + tower, once)
Run: make bench, or python bench/sft_cpu.py [--steps 12]."""
import argparse, tempfile, time
from pathlib import Path

import torch

from route2step.data import load_split
from route2step.modules.models import build_tiny, vision_tower
from route2step.provenance import find_repo_root, write_bench
from route2step.world.render import FrameSource
from route2step.modules.sft import TrainConfig, expert_samples, train_sft, cache_sample_features
from route2step.modules.vision import FeatureStore
from route2step.world.worlds import build_world, read_steps

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument('--steps', type=int, default=12); ap.add_argument('--batch', type=int, default=32)
args = ap.parse_args()
root = find_repo_root(Path(__file__).parent)
world = root / 'runs' / 'embedded' / 'world'
if not (world / 'world.json').exists(): build_world(world, 'embedded', 0, progress=False)
d = world / 'datasets' / 'R2R_embedded' / 'train'
sp, al = load_split(d / 'train.json.gz'), read_steps(d / 'train_steps.json')
eps = sp.episodes[:60]
fig = {'threads': torch.get_num_threads(), 'batch_size': args.batch, 'steps': args.steps}
with tempfile.TemporaryDirectory() as tmp:
    for module in ('mia', 'mag'):
        samples = expert_samples(eps, sp.trajectories, al, module)
        model, proc = build_tiny([e.instruction_text for e in sp.episodes], 'embedded')
        fs = FrameSource(world / 'scene_datasets')
        store = FeatureStore(Path(tmp) / 'features', vision_tower(model), fs, 56)
        t0 = time.perf_counter(); cache_sample_features(store, samples, progress=False)
        fig.setdefault('feature_fill_s', {})[module] = time.perf_counter() - t0
        for path, kw in (('pixels', dict(features=None)), ('features', dict(features=store))):
            group = path == 'features'
            cfg = lambda n: TrainConfig(learning_rate=1e-3, max_steps=n, batch_size=args.batch, save_steps=10**6, group_by_length=group)
            out = Path(tmp) / f'{module}-{path}'
            train_sft(model, proc, samples, fs, out / 'warm', cfg(2), progress=False, **kw)     # warm-up
            t0 = time.perf_counter()
            train_sft(model, proc, samples, fs, out / 'run', cfg(args.steps), progress=False, **kw)
            dt = time.perf_counter() - t0
            fig[f'{module}_{path}_samples_per_s'] = args.steps * args.batch / dt
            fig[f'{module}_{path}_step_s'] = dt / args.steps
            print(f"{module} ({path}): {fig[f'{module}_{path}_samples_per_s']:.1f} samples/s, {dt / args.steps:.2f} s/step", flush=True)
        fig[f'{module}_speedup'] = fig[f'{module}_features_samples_per_s'] / fig[f'{module}_pixels_samples_per_s']
        fig[f'{module}_parameters'] = sum(p.numel() for p in model.parameters())
        fs.close()
print(write_bench('sft_cpu', fig, goals={'mia_speedup': '>= 4', 'mag_speedup': '>= 4'},
                  notes='the Qwen2.5-VL backbone of the smoke / paper profiles at its tiny size, HF Trainer, 2 CPU cores; pixels vs cached tower features, same model, one run'))
