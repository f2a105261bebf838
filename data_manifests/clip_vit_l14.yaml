id: clip_vit_l14
name: CLIP ViT-L/14 (OpenAI weights; E-SPA's frozen frame-text encoder)
kind: model
homepage: https://github.com/openai/CLIP
how_to_get: |
  On a machine with internet access download
  https://openaipublic.azureedge.net/clip/models/b8cca3fd41ae0c99ba7e8951adf17d267cdb84cd88be6f7c2e0eca1737a03836/ViT-L-14.pt
  to $ROUTE2STEP_DATA/models/clip/ViT-L-14.pt. open_clip loads it by path as model "ViT-L-14-quickgelu"
  (OpenAI weights need the QuickGELU variant).
licence: MIT
root: models/clip
files:
  - path: ViT-L-14.pt
    sha256: b8cca3fd41ae0c99ba7e8951adf17d267cdb84cd88be6f7c2e0eca1737a03836
notes: |
  The sha256 is the one OpenAI's download URL embeds (and that clip.load verifies).
