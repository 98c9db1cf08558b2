"""A small heatmap network learnt from the user's labels with PyTorch on the CPU (the
``learn`` extra): a U-Net trained from random weights on augmented crops around the
animal, whose per-part maps give candidates to the skeleton tree. Nothing here imports
torch until a network is trained or run, so the default install never loads it."""

from __future__ import annotations


def torch_available() -> bool:
    """Whether PyTorch imports (the ``learn`` extra is installed and its libraries load).
    It imports torch: call it only when a network is about to be used."""
    try:
        import torch  # noqa: F401
    except (ImportError, OSError):
        return False
    return True
