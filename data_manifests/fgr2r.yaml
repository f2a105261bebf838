id: fgr2r
name: Fine-Grained R2R (FG-R2R)
kind: dataset
homepage: https://github.com/YicongHong/Fine-Grained-R2R
how_to_get: |
  git clone https://github.com/YicongHong/Fine-Grained-R2R and copy data/FGR2R_{train,val_seen,val_unseen}.json
  into $ROUTE2STEP_DATA/datasets/FGR2R/.
licence: MIT
root: datasets/FGR2R
files:
  - path: FGR2R_val_unseen.json
    bytes: 2052727
    sha256: 9f15b5ac72b444e02d61c4eac44935508cf3c6cf2d8fdd5a0e13df3f52accbf0
  - path: FGR2R_val_seen.json
    optional: true
  - path: FGR2R_train.json
    optional: true
notes: |
  Route2Step uses FG-R2R for evaluation only (never for training). val_unseen holds 783 paths, of which 613 are in
  R2R-CE val_unseen; all 1,839 R2R-CE val_unseen instructions join (checked by tests/test_conformance.py).
