"""Benchmark of tiny MIA and MAG SFT on the CPU (issue: MIA and MAG). Writes results/bench/sft_cpu.json.

  mia_samples_per_s / mag_samples_per_s   training samples per second (batch 32, the embedded size, 56x56 frames,
                                          16 frames for MIA and 8 for MAG), frames rendered and processed included
  mia_step_s / mag_step_s                 seconds per optimiser step
Run: make bench, or python bench/sft_cpu.py [--steps 12]."""
import argparse, json, os, tempfile, time
from pathlib import Path

import torch

from route2step.data import load_split
from route2step.models import build_tiny
from route2step.results import find_repo_root, write_bench
from route2step.sft import FrameSource, TrainConfig, expert_samples, train_sft
from route2step.worlds import build_world, read_steps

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
for module in ('mia', 'mag'):
    samples = expert_samples(eps, sp.trajectories, al, module)
    model, proc = build_tiny([e.instruction_text for e in sp.episodes], 'embedded')
    fs = FrameSource(world / 'scene_datasets')
    with tempfile.TemporaryDirectory() as out:
        train_sft(model, proc, samples, fs, out, TrainConfig(learning_rate=1e-3, max_steps=2, batch_size=args.batch, save_steps=10**6), progress=False)   # warm-up
        t0 = time.perf_counter()
        r = train_sft(model, proc, samples, fs, Path(out) / 'b', TrainConfig(learning_rate=1e-3, max_steps=args.steps, batch_size=args.batch, save_steps=10**6), progress=False)
        dt = time.perf_counter() - t0
    fs.close()
    fig[f'{module}_samples_per_s'] = args.steps * args.batch / dt
    fig[f'{module}_step_s'] = dt / args.steps
    fig[f'{module}_parameters'] = sum(p.numel() for p in model.parameters())
    print(f"{module}: {fig[f'{module}_samples_per_s']:.1f} samples/s, {fig[f'{module}_step_s']:.2f} s/step", flush=True)
print(write_bench('sft_cpu', fig, notes='tiny embedded-size Qwen2.5-VL, HF Trainer, frames rendered on demand (cached), 2 CPU cores'))
