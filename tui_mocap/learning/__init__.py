"""Learning from the frames the user labelled to pre-label the others, on the CPU with
numpy, SciPy and OpenCV only: per-part correlation filters, the skeleton tree as the
spatial model, a confidence per point and the frames to label next."""
