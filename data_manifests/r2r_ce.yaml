id: r2r_ce
name: R2R-CE (R2R_VLNCE_v1-3 episodes and R2R_VLNCE_v1-3_preprocessed ground truth)
kind: dataset
homepage: https://github.com/jacobkrantz/VLN-CE
how_to_get: |
  Follow "Data > Episodes: Room-to-Room (R2R)" in the VLN-CE README: download R2R_VLNCE_v1-3.zip and
  R2R_VLNCE_v1-3_preprocessed.zip (Google Drive links in that README) and unzip both into
  $ROUTE2STEP_DATA/datasets/ (default ./data/datasets/). The episodes come from R2R_VLNCE_v1-3, the per-episode
  ground truth ({split}_gt.json.gz: locations, actions, forward_steps) from the _preprocessed release.
licence: derived from Matterport3D and R2R; Matterport3D Terms of Use and CC BY-NC-SA 3.0 US
root: datasets
files:
  - path: R2R_VLNCE_v1-3/train/train.json.gz
  - path: R2R_VLNCE_v1-3/val_seen/val_seen.json.gz
  - path: R2R_VLNCE_v1-3/val_unseen/val_unseen.json.gz
    bytes: 325775
    sha256: d173d8028537f30ab652dc5d24ead737e2b6010b6a4599f974351685710d18e8
  - path: R2R_VLNCE_v1-3/test/test.json.gz
    optional: true
  - path: R2R_VLNCE_v1-3_preprocessed/train/train_gt.json.gz
  - path: R2R_VLNCE_v1-3_preprocessed/val_seen/val_seen_gt.json.gz
  - path: R2R_VLNCE_v1-3_preprocessed/val_unseen/val_unseen_gt.json.gz
    bytes: 905158
    sha256: 46a2e02c4a5e3b9d3d3c936009cbe1a4e9ea8f34156589f1e69ff1ff7080c044
notes: |
  Checksums are those of the public snapshot in ../shared/data (val_unseen: 1,839 episodes, 613 paths, 11 scenes).
  The other splits' checksums are not known here; they are reported as "unverified" when present.
