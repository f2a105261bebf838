id: rxr_ce
name: RxR-CE (RxR_VLNCE_v0, English guide episodes)
kind: dataset
homepage: https://github.com/jacobkrantz/VLN-CE
how_to_get: |
  Follow "Data > Episodes: Room-Across-Room (RxR)" in the VLN-CE README: download RxR_VLNCE_v0.zip
  (gsutil cp gs://rxr-habitat/RxR_VLNCE_v0.zip) and unzip into $ROUTE2STEP_DATA/datasets/.
licence: RxR annotations CC BY 4.0; scenes under the Matterport3D Terms of Use
root: datasets/RxR_VLNCE_v0
files:
  - path: train/train_guide.json.gz
  - path: train/train_guide_gt.json.gz
  - path: val_seen/val_seen_guide.json.gz
  - path: val_seen/val_seen_guide_gt.json.gz
  - path: val_unseen/val_unseen_guide.json.gz
  - path: val_unseen/val_unseen_guide_gt.json.gz
notes: |
  Read by route2step.pipeline.sources with dataset 'rxr' (configs/paper.yaml datasets: [r2r, rxr]): the English guide episodes
  (en-US, en-IN; VLN-CE's rxr_vlnce_english_task.yaml), 3,669 of val_unseen. The paper evaluates on the 3,570 of them whose goal is reachable: the 99 episodes of scene
  oLBMNvg9in8 have an infinite geodesic distance and are excluded (route2step.metrics excludes and counts them).
  The released guide gt uses 30-degree turns; the paper re-executes trajectories in the 15-degree action space.
