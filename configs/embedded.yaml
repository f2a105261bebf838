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
# A blocked move slides along the wall (habitat-sim's allow_sliding, true in VLN-CE's R2R-CE task, false in its RxR-CE
# tasks); a slide still counts as a collision.
allow_sliding: true
# E-SPA: the paper's settings (ESPAConfig defaults) and the embedded profile's frame-text encoder, a small CLIP
# trained on the world's train split (route2step encoder train): captions, plus E-SPA's own semantic cost of each
# frame's true step among its route's sub-instructions at the paper's tau (route_weight), label-smoothed so that it
# stays calibrated on houses never seen (route_smoothing). Measured on val_unseen (100 episodes, tau 0.05): captions
# alone leave E-SPA full worse than action + duration (4.23 against 2.47 frames mean boundary error); with the
# route-step loss unsmoothed 2.76 (its cost at the true step, 1.28, is above the flat log n, 1.24), smoothed 0.2 2.36.
espa:
  encoder:
    kind: tiny_clip
    out: runs/embedded/encoder
    epochs: 4
    stride: 2
    frame_width: 64
    frame_height: 48
    route_weight: 1.0
    route_smoothing: 0.2
# The analogue of the paper's pretrained ViT (route2step vision): the tiny models' vision tower trained on pretext
# tasks over the train houses' frames (every 2nd expert frame and 1,500 random poses per house), then frozen in every
# model; held-out scores in runs/embedded/vision/vision.json.
vision:
  epochs: 3
  batch_size: 128
  learning_rate: 0.002
  stride: 2
  random_per_house: 1500
# MIA / MAG / unified training (route2step train): the recurrent backbone (modules.recurrent, nbs/34_recurrent), VLN-CE's small
# CMA-style policies: a CNN per 64x48 RGB frame, a GRU over the text, two GRUs over the episode (MAG: over the active step), the
# previous action as an input, STOP weighted 5x. Trained by teacher forcing on the world's train split with its step
# annotations (the analogue of the paper's Landmark-RxR supervision), plus DART-style noisy expert rollouts for MAG and the
# unified policy (noisy_expert: the expert's action replaced by a random one with probability 0.2, every state labelled with
# the expert's), then on-policy rounds (DAgger on the states the policy visits, MAG told the true steps). Budgets are optimiser
# steps of `batch_size` sequences (MAG's are one step each, the others whole episodes), never wall-clock time.
# Settings chosen on val_seen (64 episodes of the train houses; the held-out houses' val_unseen is only evaluated), measured
# with this profile's world on 23 Dec: MAG told the true steps, 800 steps of expert + DART sequences: val_seen SR 14.1%
# (39.5 collisions per episode; its rollouts on train episodes 11.9%); after two on-policy rounds of 320 train episodes each
# (300 steps each): val_seen SR 29.7%, 1.9 collisions (train rollouts 11.9% -> 28.7%), so the rounds are kept and a third
# added. MIA, strict on-path accuracy on val_seen (every 2nd frame, 1,569 queries): 600 steps 80.7%, 1,500 steps 85.8%;
# 1,200 steps here to keep the run within its time. The tiny Qwen2.5-VL (backbone qwen2_5_vl) is the smoke profile's; its
# embedded results before this profile moved to the recurrent backbone are in the git history.
sft:
  stages: [mia, mag, unified]
  backbone: recurrent
  template: compact
  alignment: ground-truth
  frame_width: 64
  frame_height: 48
  seed: 0
  recurrent: {hidden: 256, stop_weight: 5.0}
  noisy_expert: {noise: 0.2, stride: 1, horizon: 2.0}
  on_policy: {rounds: 3, episode_stride: 4, max_steps: 300, learning_rate: 0.0005}
  mia: {max_steps: 1200, batch_size: 16, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  mag: {max_steps: 800, batch_size: 64, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  unified: {max_steps: 600, batch_size: 16, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  eval: {stride: 4, max_episodes: 30}
# Corrective rollouts, the ablation variants and their evaluation (route2step rollouts / variants / evaluate).
# Rollouts on an evenly spread subset of the train split with the expert-path MAG; correction checkpoints continue
# from the expert-path ones (D_E replay 1:1); evaluation on all 200 val_unseen episodes with a 120-step limit
# (the paper's 500 is the paper profile's; embedded expert paths are 52 steps on average, 95 at most).
variants:
  rollout_episodes: 40
  rollouts: {n_rollouts: 3, temperature: 0.5, horizon_factor: 2.0, horizon_pad: 6}
  replay: 1.0
  finetune: {max_steps: 150, batch_size: 32, learning_rate: 0.0005, save_steps: 50, logging_steps: 10}
  eval_split: val_unseen
  eval_episodes: 200
  max_steps: 120
  workers: 2
# Simulated real-world trials (route2step trials; paper notebook real_world): the simulated robot renders at the sensor
# size and streams JPEGs to a deployment server on a loopback port, which runs the method's checkpoints. The paper's
# protocol in miniature: tasks with 3 trials each (seeded start-heading jitter), and the indoor comparison's analogue on
# one task with 3 trials per method (frozen unified, + MIA, Route2Step). Measured times of every stage of a fresh run:
# results/bench/reproduce.json.
deploy:
  split: val_unseen
  tasks: 3
  trials: 3
  heading_jitter_deg: 10
  method: level_separated
  controlled: {task: 0, trials: 3, methods: [unified, unified+MIA, level_separated]}
# Paper-notebook parameters sized for this profile (route2step reproduce passes them to papermill): MIA direct on
# every 4th on-path frame of 24 val_unseen episodes and every 20th pose of each off-path query.
notebooks:
  semantic_progress_robustness: {max_episodes: 24, stride: 4, deviated_stride: 20}
# How `route2step reproduce` uses the machine: independent stages and notebooks run side by side in 2 processes with one CPU
# thread each (the small models run at batch size one, which leaves a second core mostly idle).
reproduce:
  lanes: 2
