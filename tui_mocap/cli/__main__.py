"""``python -m tui_mocap.cli``, as the old single-module command line could be run."""

from . import main

if __name__ == "__main__":  # a walk over every module imports this one too
    raise SystemExit(main())
