id: route2step_checkpoints
name: Released Route2Step MIA and MAG checkpoints (Qwen2.5-VL-3B fine-tunes)
kind: model
homepage: https://sisyphus-hxy.github.io/Route2Step/
how_to_get: |
  Follow the links on the project page; place the MIA checkpoint in $ROUTE2STEP_DATA/models/Route2Step-MIA-3B/
  and the MAG checkpoint in $ROUTE2STEP_DATA/models/Route2Step-MAG-3B/ (Hugging Face folders: config.json,
  safetensors shards, tokenizer and processor files).
licence: see the project page (derived from Qwen2.5-VL-3B-Instruct, Qwen Research License)
root: models
globs:
  - pattern: "Route2Step-MIA-3B/config.json"
    count: 1
  - pattern: "Route2Step-MIA-3B/*.safetensors"
  - pattern: "Route2Step-MAG-3B/config.json"
    count: 1
  - pattern: "Route2Step-MAG-3B/*.safetensors"
notes: |
  Their input protocol (system prompt, action text, <think>/<answer> format) is in ../shared/DESIGN.md and is what
  route2step's "released" prompt template reproduces. Folder names are this artifact's convention.
