id: qwen2_5_vl_7b
name: Qwen2.5-VL-7B-Instruct (base of the unified single-model baseline)
kind: model
homepage: https://huggingface.co/Qwen/Qwen2.5-VL-7B-Instruct
how_to_get: |
  On a machine with internet access: huggingface-cli download Qwen/Qwen2.5-VL-7B-Instruct
  --local-dir $ROUTE2STEP_DATA/models/Qwen2.5-VL-7B-Instruct, then copy the folder here.
licence: Apache-2.0
root: models/Qwen2.5-VL-7B-Instruct
files:
  - path: config.json
  - path: generation_config.json
  - path: model.safetensors.index.json
  - path: model-00001-of-00005.safetensors
  - path: model-00002-of-00005.safetensors
  - path: model-00003-of-00005.safetensors
  - path: model-00004-of-00005.safetensors
  - path: model-00005-of-00005.safetensors
  - path: preprocessor_config.json
  - path: tokenizer.json
  - path: tokenizer_config.json
  - path: vocab.json
  - path: merges.txt
  - path: chat_template.json
    optional: true
