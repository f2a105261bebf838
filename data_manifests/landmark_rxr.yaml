id: landmark_rxr
name: Landmark-RxR (sub-instruction / sub-path annotations of RxR)
kind: dataset
homepage: https://github.com/hekj/Landmark-RxR
how_to_get: |
  Download the Landmark-RxR annotation files from the project repository and place them in
  $ROUTE2STEP_DATA/datasets/Landmark-RxR/. A file needs "landmark" and the split name in its name
  (e.g. landmark_rxr_val_unseen.json); records carry instruction_id, path, sub_paths and sub_instructions.
licence: see the Landmark-RxR repository (derived from RxR, CC BY 4.0)
root: datasets/Landmark-RxR
globs:
  - pattern: "*andmark*train*.json*"
  - pattern: "*andmark*val_unseen*.json*"
notes: |
  Used by the paper as RxR training supervision (mapped onto RxR-CE trajectories) and for the MIA probe.
  No real file is available to this project; the reader is tested on a fixture in the public loaders' schema.
