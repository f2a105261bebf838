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
# tasks); a slide still counts as a collision. Measured on the 100 val_unseen episodes, MAG told the true steps: without
# sliding most episodes end at the step limit pressed against a door jamb or a piece of furniture (64 of 100 with more
# than 10 collisions); with sliding, the expert-path MAG of sft.seed 0 goes from SR 8% to 17%, of seed 1 from 10% to 17%.
# False until results/ are regenerated with it (a fresh `make reproduce` of this profile takes over two hours; issue 16).
allow_sliding: false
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
# MIA / MAG supervised fine-tuning (route2step train): tiny Qwen2.5-VL models, language model trained from scratch and
# the pretrained tower frozen (tower: true), on the world's train split with its step annotations (the analogue of the
# paper's Landmark-RxR supervision), compact prompts, 56x56 frames. The tower's features are computed once per frame
# and read from runs/embedded/features/ (cache_features), so training runs only the merger and the language model.
# Extra states: 4 near-goal poses per episode (answer: stop) and 20 off-path poses per episode for MAG and the action
# task (answer: the expert's chunk from there). MAG's compact prompt is the interface alone, text before frames, and
# 4 frames from the latest 8 (interface.COMPACT; the released template shows 8 of the latest 40).
# The appendix's optimiser settings; a from-scratch learning rate. MAG gets 4,000 steps: measured on 40 val_unseen
# episodes, 800 steps leave it at the label prior (P(stop) 0.10 at goal frames, 0.05 mid-path; off-path first action
# 25%), 4,000 steps separate the goal (P(stop) 0.42 vs 0.05 mid-path; off-path 29%) and MAG told the true steps reaches
# SR 9% on the 100 val_unseen episodes, where it had 0. MIA gets 3,000 steps: measured on 30 val_unseen episodes (346
# frames), 450 steps copy a sub-instruction exactly in 7.8% of replies (strict on-path accuracy 37.6%), 3,000 steps in
# 60.1% (58.7%). The unified baseline gets as many samples as MIA and MAG together (the same budget).
# Wall-contact states (wall_contact): 10 per episode for MAG and the action task, walked from a random expert frame on a
# random heading until a move is blocked (at most 40 moves), answered with the expert's chunk from the expert's pose.
# Measured on the 100 val_unseen episodes, MAG told the true steps (sft.seed 0): expert path SR 8% -> 11% without
# sliding, 17% -> 19% with it; after the on-policy round 6% -> 14% without sliding, 19% with it (20% rolled out sliding).
# Off (no wall_contact key) until results/ are regenerated with it, with allow_sliding.
# With wall contacts, sliding and MAG told the true steps (SR 19% at 4,000 steps), measured and left as they are: 8,000
# steps 16% (its train loss still falling, 0.25 at the end), 8 of the latest 40 frames 18%, the tower trained 9%.
# Then one on-policy round (route2step.on_policy) for MAG and the unified baseline alike: rolled out on every 4th train
# episode (MAG told the true steps), every visited state labelled with the expert's chunk, 1,500 more steps on D_E and
# those states. Measured on the 100 val_unseen episodes, MAG told the true steps: SR 9% -> 17%, collisions 50.6 -> 21.4
# per episode (retrained in a later session, without sliding: SR 8% -> 6%, collisions 57.8 -> 30.4; one seed's draw moves
# SR by several points). Measured and left off: a second round (SR 10%, collisions 18.8), and the expert taking half the decisions
# of the rollouts (expert_share 0.5: SR 13%, collisions 50.6, the wall states are no longer visited).
sft:
  stages: [mia, mag, unified]
  template: compact
  alignment: ground-truth
  size: embedded
  image_size: 56
  frame_width: 64
  frame_height: 48
  seed: 0
  tower: true
  cache_features: true
  near_goal: {per_route: 4}
  off_path: {per_route: 20}
  on_policy: {rounds: 1, episode_stride: 4, max_steps: 1500, learning_rate: 0.0005, expert_share: 0.0}
  mia: {max_steps: 3000, batch_size: 32, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  mag: {max_steps: 4000, batch_size: 32, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  unified: {max_steps: 7000, batch_size: 32, learning_rate: 0.001, save_steps: 100, logging_steps: 10}
  eval: {stride: 4, max_episodes: 30}
# Corrective rollouts, the ablation variants and their evaluation (route2step rollouts / variants / evaluate).
# Rollouts on an evenly spread subset of the train split with the expert-path MAG; correction checkpoints continue
# from the expert-path ones (D_E replay 1:1); evaluation on all 100 val_unseen episodes with a 120-step limit
# (the paper's 500 is the paper profile's; embedded expert paths are 52 steps on average, 95 at most).
variants:
  rollout_episodes: 40
  rollouts: {n_rollouts: 3, temperature: 0.5, horizon_factor: 2.0, horizon_pad: 6}
  replay: 1.0
  finetune: {max_steps: 48, batch_size: 32, learning_rate: 0.0005, save_steps: 24, logging_steps: 10}
  eval_split: val_unseen
  eval_episodes: 100
  max_steps: 120
  workers: 2
# Simulated real-world trials (route2step trials; paper notebook real_world): the simulated robot renders at the sensor
# size and streams JPEGs to a deployment server on a loopback port, which runs the method's checkpoints. The paper's
# protocol in miniature: tasks with 3 trials each (seeded start-heading jitter), and the indoor comparison's analogue on
# one task with 3 trials per method (frozen unified, + MIA, Route2Step). A fresh `make reproduce` no longer fits the
# hour on 2 CPU cores: the training lengths that let the tiny models learn (above) cost more than an hour by themselves
# (measured times of every stage in results/bench/reproduce.json).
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
