# The default profile of `make reproduce`: CPU only, no downloads, every number measured on this machine.
profile: embedded
description: >
  Embedded profile: procedurally generated houses rendered by Panda3D's software renderer, tiny randomly
  initialised models of the paper's architectures trained on CPU, and the small real conformance files.
# Where tables and figures go (committed for this profile, so a reader sees the numbers without running anything).
results_dir: results
# Scratch space of this profile (executed notebooks, generated worlds, checkpoints): never committed.
run_dir: runs/embedded
# Folders searched for VLN-CE-format datasets (relative to the repository root).
dataset_roots:
  - ${ROUTE2STEP_DATA:-data}/datasets
  - ${ROUTE2STEP_CONFORMANCE_DATA:-../shared/data}
  - runs/embedded/world/datasets
# The embedded world (route2step world --profile embedded): 16 train + 4 held-out houses, 35% with stairs.
world:
  preset: embedded
  seed: 0
  out: runs/embedded/world
# Sensor and agent of the embedded simulator (the paper's 640x480 is the paper profile's).
sensor:
  width: 128
  height: 96
  hfov_deg: 79
# E-SPA: the paper's settings (ESPAConfig defaults) and the embedded profile's frame-text encoder, a small CLIP
# trained on the world's train split (route2step encoder train).
espa:
  encoder:
    kind: tiny_clip
    out: runs/embedded/encoder
    epochs: 6
    stride: 2
    frame_width: 64
    frame_height: 48
# MIA / MAG supervised fine-tuning (route2step train): tiny Qwen2.5-VL models trained from scratch on the world's
# train split with its step annotations (the analogue of the paper's Landmark-RxR supervision), compact prompts,
# 56x56 frames. The appendix's optimiser settings; a from-scratch learning rate.
sft:
  stages: [mia, mag, unified]
  template: compact
  alignment: ground-truth
  size: embedded
  image_size: 56
  frame_width: 64
  frame_height: 48
  seed: 0
  mia: {max_steps: 700, batch_size: 32, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  mag: {max_steps: 700, batch_size: 32, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  unified: {max_steps: 400, batch_size: 32, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  eval: {stride: 3, max_episodes: 50}
# Corrective rollouts, the ablation variants and their evaluation (route2step rollouts / variants / evaluate).
# Rollouts on an evenly spread subset of the train split with the expert-path MAG; correction checkpoints continue
# from the expert-path ones (D_E replay 1:1); evaluation on an evenly spread val_unseen subset with a 150-step limit
# (the paper's 500 is the paper profile's; embedded expert paths are 52 steps on average, 95 at most).
variants:
  rollout_episodes: 64
  rollouts: {n_rollouts: 3, temperature: 0.5, horizon_factor: 2.0, horizon_pad: 6}
  replay: 1.0
  finetune: {max_steps: 120, batch_size: 32, learning_rate: 0.0005, save_steps: 40, logging_steps: 10}
  eval_split: val_unseen
  eval_episodes: 60
  max_steps: 150
  workers: 2
