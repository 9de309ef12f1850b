"""``python -m sct_cli ...`` is ``sct ...`` (e.g. ``accelerate launch -m sct_cli train sft --config F``)."""

from .main import main

main()
