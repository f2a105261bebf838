"""GPU-readiness check of the paper's SFT (issue: MIA and MAG). Writes results/bench/sft_gpu.json on a CUDA machine.

Builds the real Qwen2.5-VL-3B configuration with random weights (nothing is downloaded) in bf16, freezes the vision
transformer (merger and language model trainable, as the appendix), and runs SFT steps on MIA-shaped inputs: 16 frames
at the paper's 640x480 (the Qwen processor's default pixel budget), a 60-word instruction and a 12-token answer. It
reports tokens/s, seconds per step, peak GPU memory and model FLOPs utilisation (6 · trainable-path parameters ·
tokens / step time / peak bf16 FLOPs of the device). Sized to finish in under 5 minutes on one H100.
Without a GPU it says so and writes nothing. Run: python bench/sft_gpu.py [--steps 10] [--batch 1]."""
import argparse, math, sys, time

ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
ap.add_argument('--steps', type=int, default=10); ap.add_argument('--batch', type=int, default=1)
ap.add_argument('--frames', type=int, default=16); ap.add_argument('--peak-tflops', type=float, default=None,
                help='peak dense bf16 TFLOP/s of the GPU (default: 989 for H100/H200, else ask)')
args = ap.parse_args()
import torch
if not torch.cuda.is_available():
    print('sft_gpu: no CUDA device here; this check is left ready and has not run (results/bench/sft_gpu.json not written)')
    sys.exit(0)
import numpy as np
from transformers import Qwen2_5_VLConfig, Qwen2_5_VLForConditionalGeneration, Qwen2VLImageProcessor
from route2step.provenance import write_bench
from route2step.modules.sft import freeze_vision

torch.manual_seed(0)
dev = 'cuda'
# the released Qwen2.5-VL-3B-Instruct configuration (text hidden 2048, 36 layers; vision depth 32, hidden 1280)
cfg = Qwen2_5_VLConfig(
    text_config=dict(vocab_size=151936, hidden_size=2048, intermediate_size=11008, num_hidden_layers=36, num_attention_heads=16,
                     num_key_value_heads=2, max_position_embeddings=128000, rms_norm_eps=1e-6, tie_word_embeddings=True,
                     rope_parameters={'rope_type': 'default', 'rope_theta': 1000000.0, 'mrope_section': [16, 24, 24]}),
    vision_config=dict(depth=32, hidden_size=1280, intermediate_size=3420, num_heads=16, patch_size=14, spatial_merge_size=2,
                       temporal_patch_size=2, window_size=112, out_hidden_size=2048, fullatt_block_indexes=[7, 15, 23, 31]),
    tie_word_embeddings=True)
t0 = time.time()
with torch.device(dev):
    model = Qwen2_5_VLForConditionalGeneration(cfg).to(torch.bfloat16)
model.gradient_checkpointing_enable()
counts = freeze_vision(model)
print(f"built in {time.time() - t0:.0f} s: {sum(p.numel() for p in model.parameters()) / 1e9:.3f} B parameters, trainable {counts['trainable'] / 1e9:.3f} B", flush=True)
ip = Qwen2VLImageProcessor()                   # Qwen's defaults: 640x480 frames stay 644x476-ish (multiples of 28)
frames = [np.random.default_rng(i).integers(0, 255, (480, 640, 3), dtype=np.uint8) for i in range(args.frames)]
pix = ip(images=frames, return_tensors='pt')
thw = pix['image_grid_thw']
vis_tokens = int(thw.prod(-1).sum()) // 4
text_tokens = 150
ids = torch.randint(0, 150000, (args.batch, vis_tokens + text_tokens))
pos = 10
for n in (thw.prod(-1) // 4).tolist():       # image placeholder runs
    ids[:, pos:pos + n] = cfg.image_token_id; pos += n + 4
labels = ids.clone(); labels[:, :-12] = -100
batch = {'input_ids': ids.to(dev), 'attention_mask': torch.ones_like(ids).to(dev), 'labels': labels.to(dev),
         'pixel_values': pix['pixel_values'].repeat(args.batch, 1).to(dev, torch.bfloat16), 'image_grid_thw': thw.repeat(args.batch, 1).to(dev)}
opt = torch.optim.AdamW([p for p in model.parameters() if p.requires_grad], lr=1e-5, weight_decay=0.1, fused=True)
torch.cuda.reset_peak_memory_stats()
times = []
for s in range(args.steps + 2):
    torch.cuda.synchronize(); t = time.perf_counter()
    loss = model(**batch).loss
    loss.backward(); torch.nn.utils.clip_grad_norm_(model.parameters(), 1.0); opt.step(); opt.zero_grad(set_to_none=True)
    torch.cuda.synchronize(); times.append(time.perf_counter() - t)
    print(f"step {s}: {times[-1]:.2f} s, loss {loss.item():.3f}", flush=True)
step = float(np.mean(times[2:]))
tokens = ids.numel()
name = torch.cuda.get_device_name()
peak = args.peak_tflops or (989.0 if ('H100' in name or 'H200' in name) else float('nan'))
lm_params = sum(p.numel() for n, p in model.named_parameters() if 'visual' not in n)
vis_params = sum(p.numel() for n, p in model.named_parameters() if 'visual' in n)
flops = 6 * lm_params * tokens + 2 * vis_params * int(thw.prod(-1).sum()) * args.batch       # frozen ViT: forward only
fig = {'device': name, 'batch_size': args.batch, 'frames': args.frames, 'visual_tokens': vis_tokens * args.batch, 'tokens_per_step': tokens,
       'step_s': step, 'tokens_per_s': tokens / step, 'peak_memory_gib': torch.cuda.max_memory_allocated() / 2**30,
       'mfu': flops / step / (peak * 1e12) if math.isfinite(peak) else None, 'parameters_b': sum(p.numel() for p in model.parameters()) / 1e9,
       'gradient_checkpointing': True}
print(write_bench('sft_gpu', fig, goals={'runtime': '< 5 min on one H100'}))
for k, v in fig.items(): print(f"  {k}: {v}")
