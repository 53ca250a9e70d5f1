"""The files a backbone checkpoint of ``vtb train-backbone`` keeps beside lerobot's, named
apart from the loader so that reading the names (the command line's defaults) imports no
torch."""

SUMMARY = "vtb_backbone.json"
"""Written beside the weights by ``vtb train-backbone``: inputs, state names, training."""
VLM_FOLDER = "vlm"
"""A checkpoint's own vision-language model folder (architecture, processor, tokenizer),
which its ``vlm_model_name`` and tokenizer step are pointed at wherever the checkpoint lies."""
PEFT_BASE = "base"
"""A LoRA fine-tune's copy of the pretrained weights it adapts (``vtb train-backbone --peft``)."""
