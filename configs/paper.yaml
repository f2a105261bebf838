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
# E-SPA with CLIP ViT-L/14 (OpenAI weights, QuickGELU) from a local checkpoint, frames at 224x224.
espa:
  encoder:
    kind: open_clip
    model: ViT-L-14-quickgelu
    checkpoint: ${ROUTE2STEP_DATA:-data}/models/clip/ViT-L-14.pt
    frame_width: 224
    frame_height: 224
