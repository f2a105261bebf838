# The paper's setting: R2R-CE / RxR-CE on Matterport3D through habitat-sim, Qwen2.5-VL-3B (7B for the unified
# baseline) from local checkpoints, CLIP ViT-L/14, all-MiniLM-L6-v2; GPUs. Data layout: data_manifests/ and
# `route2step data check`.
profile: paper
description: >
  Paper profile: real data and models from local copies under ${ROUTE2STEP_DATA:-data} (see data_manifests/).
results_dir: results/paper
run_dir: runs/paper
data_root: ${ROUTE2STEP_DATA:-data}
dataset_roots:
  - ${ROUTE2STEP_DATA:-data}/datasets
# The datasets the tables report (sources.profile_datasets; evaluate / perturb --dataset): R2R-CE (R2R_VLNCE_v1-3 episodes,
# R2R_VLNCE_v1-3_preprocessed gt, FG-R2R for the MIA probe) and RxR-CE (RxR_VLNCE_v0/{split}/{split}_guide.json.gz and
# _guide_gt.json.gz: the English guide episodes, en-US and en-IN as VLN-CE's rxr_vlnce_english_task.yaml, the 30-degree gt
# turns executed as 15-degree ones; Landmark-RxR/*landmark*{split}*.json for the probe and the mapped steps). RxR-CE
# val_unseen's English subset holds 3,669 episodes; the 99 of scene oLBMNvg9in8 have an unreachable goal and are excluded
# (metrics: excluded, counted), leaving the paper's 3,570. Tables 1 (RxR-CE val_unseen) and 4 (Landmark-RxR) read these;
# a dataset whose files are absent leaves its rows out with a note naming the files looked for (data_manifests/rxr_ce.yaml,
# landmark_rxr.yaml). Training (training.stage_samples) reads both, as the paper: R2R-CE's train split with E-SPA's alignments,
# then RxR-CE's English guide train episodes with Landmark-RxR's train sub-paths mapped onto them as the steps (ids
# prefixed rxr-); with rxr listed, `route2step train` stops with the files it looked for when RxR's train files are absent.
datasets: [r2r, rxr]
# The paper's evaluation protocol (StreamVLN sensor-action protocol).
sensor:
  width: 640
  height: 480
  hfov_deg: 79
forward_step_m: 0.25
turn_angle_deg: 15
max_episode_steps: 500
success_distance_m: 3.0
simulator: habitat
# allow_sliding is left out: habitat follows the official evaluation, which keeps habitat-lab v0.2.4's default and slides
# along walls in R2R-CE's and RxR-CE's episodes (sources.slides_along_walls; true/false or {r2r: .., rxr: ..} overrides it).
# released: is left out too: the released protocol takes each official script's defaults for its dataset (MIA
# re-segmentation and English episodes only on RxR-CE; sources.released_options; `route2step profile show paper` lists them).
# E-SPA with CLIP ViT-L/14 (OpenAI weights, QuickGELU) from a local checkpoint, frames at 224x224.
espa:
  encoder:
    kind: open_clip
    model: ViT-L-14-quickgelu
    checkpoint: ${ROUTE2STEP_DATA:-data}/models/clip/ViT-L-14.pt
    frame_width: 224
    frame_height: 224
# MIA / MAG SFT as the appendix configures it: Qwen2.5-VL-3B-Instruct, frozen ViT, global batch 128 on 4 GPUs
# (8 per device x 4 accumulation steps x 4 ranks), lr 1e-5 for expert-path initialisation, bf16, DeepSpeed ZeRO-3.
# Launch: torchrun --nproc_per_node 4 -m route2step.cli train --profile paper --module mia
sft:
  stages: [mia, mag, unified]
  template: released
  alignment: espa
  base_model: ${ROUTE2STEP_DATA:-data}/models/Qwen2.5-VL-3B-Instruct
  image_size: 448
  frame_width: 640
  frame_height: 480
  mia: {max_steps: 6000, batch_size: 8, grad_accum: 4, learning_rate: 0.00001, save_steps: 500, deepspeed: configs/deepspeed_zero3.json, dataloader_workers: 8}
  mag: {max_steps: 6000, batch_size: 8, grad_accum: 4, learning_rate: 0.00001, save_steps: 500, deepspeed: configs/deepspeed_zero3.json, dataloader_workers: 8}
  unified: {max_steps: 6000, batch_size: 8, grad_accum: 4, learning_rate: 0.00001, save_steps: 500, deepspeed: configs/deepspeed_zero3.json, dataloader_workers: 8,
            base_model: "${ROUTE2STEP_DATA:-data}/models/Qwen2.5-VL-7B-Instruct"}
# Corrective rollouts on R2R-CE train (every episode; MAG samples at temperature 0.5, three rollouts per segment, an
# intervention-assisted rollout when all fail), the correction checkpoints (expert-path + corrective samples, one
# replayed D_E sample per corrective one, lr 5e-6; the step count is ours, the paper does not give it), and the
# evaluation on all of val_unseen with the 500-step limit. `route2step reproduce --profile paper` runs these stages
# after the training above (whose finished checkpoints, e.g. from the torchrun launch, it reuses).
variants:
  rollout_episodes: null
  rollouts: {attempts: 2, temperature: 0.5}
  replay: 1.0
  finetune: {max_steps: 3000, batch_size: 8, grad_accum: 4, learning_rate: 0.000005, save_steps: 500, deepspeed: configs/deepspeed_zero3.json, dataloader_workers: 8}
  eval_split: val_unseen
  eval_episodes: null
  max_steps: 500
  workers: 1
