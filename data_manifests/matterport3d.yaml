id: matterport3d
name: Matterport3D scenes for habitat-sim (mp3d .glb + .navmesh)
kind: scenes
homepage: https://niessner.github.io/Matterport/
how_to_get: |
  Sign the Matterport3D Terms of Use (see the homepage) to receive download_mp.py, then
  python download_mp.py --task habitat -o $ROUTE2STEP_DATA/scene_datasets/mp3d/ and unzip so that each scene is
  mp3d/<scan>/<scan>.glb with its .navmesh beside it (the layout VLN-CE's scene_id "mp3d/<scan>/<scan>.glb" expects).
licence: Matterport3D Terms of Use (non-commercial academic research)
root: scene_datasets
globs:
  - pattern: "mp3d/*/*.glb"
    count: 90
  - pattern: "mp3d/*/*.navmesh"
    count: 90
files:
  # the 11 val_unseen scenes of R2R-CE
  - path: mp3d/2azQ1b91cZZ/2azQ1b91cZZ.glb
  - path: mp3d/8194nk5LbLH/8194nk5LbLH.glb
  - path: mp3d/EU6Fwq7SyZv/EU6Fwq7SyZv.glb
  - path: mp3d/QUCTc6BB5sX/QUCTc6BB5sX.glb
  - path: mp3d/TbHJrupSAjP/TbHJrupSAjP.glb
  - path: mp3d/X7HyMhZNoso/X7HyMhZNoso.glb
  - path: mp3d/Z6MFQCViBuw/Z6MFQCViBuw.glb
  - path: mp3d/oLBMNvg9in8/oLBMNvg9in8.glb
  - path: mp3d/pLe4wQe7qrG/pLe4wQe7qrG.glb
  - path: mp3d/x8F5xyUWy9e/x8F5xyUWy9e.glb
  - path: mp3d/zsNo4HB9uLZ/zsNo4HB9uLZ.glb
notes: |
  The embedded world's loader reads any .glb (y up, metres), so an MP3D scene can also be opened with the
  embedded renderer for inspection.
