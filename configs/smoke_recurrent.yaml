# The smoke profile with the recurrent backbone (modules.recurrent; the embedded default): the same world and chain at their
# smallest, so that `make test` trains and evaluates both backbones end to end (smoke keeps the tiny Qwen2.5-VL).
profile: smoke_recurrent
description: >
  Smoke profile with the recurrent backbone: the embedded chain at its smallest size, to check that every stage runs end to end.
results_dir: runs/smoke_recurrent/results
run_dir: runs/smoke_recurrent
dataset_roots:
  - ${ROUTE2STEP_CONFORMANCE_DATA:-../shared/data}
  - runs/smoke_recurrent/world/datasets
world:
  preset: smoke
  seed: 0
  out: runs/smoke_recurrent/world
sensor:
  width: 64
  height: 48
  hfov_deg: 79
espa:
  encoder:
    kind: tiny_clip
    out: runs/smoke_recurrent/encoder
    epochs: 2
    stride: 4
    frame_width: 64
    frame_height: 48
# The vision tower pretrained on the world (route2step vision), at its smallest.
vision: {epochs: 1, batch_size: 32, stride: 8, random_per_house: 20}
sft:
  stages: [mia, mag, unified]
  backbone: recurrent
  recurrent: {hidden: 32, recovering_weight: 10.0}
  noisy_expert: {noise: 0.3, stride: 1}
  # on-policy rounds of MAG and the unified baseline (route2step.on_policy), at their smallest
  on_policy: {rounds: 1, episode_stride: 8, fixed_episodes: true, epochs: 1.0, rollout_steps: 6, expert_share: 0.5}
  template: compact
  alignment: ground-truth
  size: smoke
  image_size: 56
  frame_width: 64
  frame_height: 48
  seed: 0
  mia: {epochs: 2, batch_size: 4, learning_rate: 0.001, save_steps: 3, logging_steps: 1}
  mag: {epochs: 1, batch_size: 16, learning_rate: 0.001, save_steps: 3, logging_steps: 1}
  unified: {epochs: 1, batch_size: 4, learning_rate: 0.001, save_steps: 3, logging_steps: 1}
  eval: {stride: 10, max_episodes: 2}
variants:
  rollout_episodes: 3
  rollouts: {attempts: 2, intervention_steps: 20, expert_steps: 20, passes: 2}
  finetune: {epochs: 1}
  seeds: 2
  eval_split: val_unseen
  eval_episodes: 3
  max_steps: 20
  workers: 1
  lockstep: 3
  new_world_seed: 5
# Simulated real-world trials (route2step trials): the robot client and the deployment server over loopback HTTP.
deploy:
  tasks: 2
  trials: 1
  controlled: {trials: 1}
  max_steps: 12
# Paper-notebook parameters sized for this profile (route2step reproduce passes them to papermill).
notebooks:
  semantic_progress_robustness: {max_episodes: 2, stride: 6, deviated_stride: 40}
# Side by side as in the embedded profile, so that `make test` runs the same code path.
reproduce:
  lanes: 2
