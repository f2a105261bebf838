id: qwen2_5_vl_3b
name: Qwen2.5-VL-3B-Instruct (base of MIA and MAG)
kind: model
homepage: https://huggingface.co/Qwen/Qwen2.5-VL-3B-Instruct
how_to_get: |
  On a machine with internet access: huggingface-cli download Qwen/Qwen2.5-VL-3B-Instruct
  --local-dir $ROUTE2STEP_DATA/models/Qwen2.5-VL-3B-Instruct, then copy the folder here. route2step loads it
  with local_files_only=True and never downloads.
licence: Qwen Research License (see the model card)
root: models/Qwen2.5-VL-3B-Instruct
files:
  - path: config.json
  - path: generation_config.json
  - path: model.safetensors.index.json
  - path: model-00001-of-00002.safetensors
  - path: model-00002-of-00002.safetensors
  - path: preprocessor_config.json
  - path: tokenizer.json
  - path: tokenizer_config.json
  - path: vocab.json
  - path: merges.txt
  - path: chat_template.json
    optional: true
notes: |
  3.755 B parameters (vision tower 669 M, merger 37 M), measured on the meta device with the real config.
