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
# The analogue of the paper's pretrained ViT (route2step vision): the recurrent backbone's frame encoder (a 4-layer CNN on
# 64x48 frames) trained on pretext tasks over the train houses' frames (every 2nd expert frame and 1,500 random poses per
# house), then frozen in every model, its features of every training frame cached once (runs/embedded/features/recurrent/);
# held-out scores in runs/embedded/vision/vision.json. Freezing it costs nothing measurable on val_seen: MAG told the true
# steps, D_E + DART, 4 epochs, SR 4.7% with the encoder frozen, 4.7% with it trained end to end (64 episodes).
vision:
  epochs: 3
  batch_size: 128
  learning_rate: 0.002
  stride: 2
  random_per_house: 1500
# MIA / MAG / unified training (route2step sequences, then route2step train): the recurrent backbone (modules.cma, nbs/33b;
# modules.recurrent, nbs/34), VLN-CE's CMA policy in small over the frozen frame encoder; MAG's GRU states run over the active
# step, MIA's and the unified policy's over the episode; STOP weighted 5x. The shared expert-path start of every row of the
# correction study: each module trained on D_E (the world's train split with its step annotations, the analogue of the
# paper's Landmark-RxR supervision); MAG and the unified policy also on DART rollouts (noisy_expert: one per route, the
# expert's action replaced by a random one with probability 0.2, every state labelled with the expert's) and three
# goal-directed DAgger rounds (on_policy: MAG told the true steps, on the same quarter of the train episodes each round,
# every visited state labelled with the expert's action; the corrective rollouts use the other three quarters).
# Budgets are epochs over the sequences, never wall-clock time.
# Settings chosen on val_seen (64 episodes of the train houses; val_unseen is only evaluated), 24 Dec, MAG told the true
# steps: D_E + DART 4 epochs SR 4.7% (82.8 collisions per episode), 10 epochs 9.4% (55.7); then 3 rounds of 1 epoch at
# 5e-4: 26.6% (4.7 collisions; the rounds' own rollouts 17.5 -> 26.6 -> 33.8%), so the rounds stay in the shared start.
sft:
  stages: [mia, mag, unified]
  backbone: recurrent
  template: compact
  alignment: ground-truth
  frame_width: 64
  frame_height: 48
  seed: 0
  recurrent: {hidden: 256, stop_weight: 5.0, recovering_weight: 10.0}
  noisy_expert: {noise: 0.2, stride: 1, horizon: 2.0}
  on_policy: {rounds: 3, episode_stride: 4, fixed_episodes: true, epochs: 1.0, learning_rate: 0.0005}
  mia: {epochs: 15, batch_size: 16, learning_rate: 0.001, save_steps: 500, logging_steps: 20}
  mag: {epochs: 10, batch_size: 64, learning_rate: 0.001, save_steps: 500, logging_steps: 20}
  unified: {epochs: 10, batch_size: 16, learning_rate: 0.001, save_steps: 500, logging_steps: 20}
  eval: {stride: 4, max_episodes: 30}
# The correction study (route2step rollouts / variants / evaluate), as the official code runs it: corrective rollouts with the
# expert-path MAG on the train episodes no on-policy round uses (960), chained segments, at most 2 attempts per segment at
# temperature 0.5 over ceil(3 L) actions, one intervention rollout when both fail; two passes (each its own seeds) so that
# D_S holds more than 1.5x MIA's D_E states (the paper's ratio is about 1.9; one pass gives about 1.4x). An attempt ends 8
# actions after its best reaching state (patience; the official one walks on to its horizon): on 64 train episodes, 60 of
# the 64 chained trajectories were the same as without it (4,167 states against 4,200), in 14 s instead of 25. Every correction checkpoint is a fine-tune from
# the expert-path checkpoint over its whole training set and the row's corrective set, 2 epochs at half its learning rate
# (the official stage 2), with 3 seeds; the replay-only twins mia+R and mag+R the same over the training set alone.
# Evaluation on all 200 val_unseen episodes with a 120-step limit (the paper's 500 is the paper profile's; embedded expert
# paths are 52 steps on average, 95 at most), 16 episodes side by side per process; and on the val_unseen houses of a world
# generated with seed 1 (route2step new-houses), which no model trained or was tuned on.
variants:
  rollouts: {passes: 2, patience: 8}
  finetune: {epochs: 2}
  seeds: 3
  eval_split: val_unseen
  eval_episodes: 200
  max_steps: 120
  workers: 1
  lockstep: 16
  new_world_seed: 1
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
