"""Recently opened motion files, kept in a small JSON file in the user's config folder.

``TUI_MOCAP_RECENT`` names another file (tests point it at a temporary folder).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

RECENT_ENV = "TUI_MOCAP_RECENT"
RECENT_LIMIT = 10


def recent_file() -> Path:
    """Where the list lives: ``$TUI_MOCAP_RECENT``, else ``$XDG_CONFIG_HOME/tui-mocap/recent.json``."""
    override = os.environ.get(RECENT_ENV)
    if override:
        return Path(override)
    config = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(config) / "tui-mocap" / "recent.json"


def load_recent(store: Path | None = None) -> list[Path]:
    """Most recent first; a missing or damaged list is an empty one."""
    store = store or recent_file()
    from .bounded_input import loads_bounded_json, read_regular_file
    from .errors import MotionFileError

    try:
        entries = loads_bounded_json(read_regular_file(store).decode("utf-8"), allow_non_finite=True).get("files", [])
    except (OSError, ValueError, AttributeError, MotionFileError):  # a fifo or deep nesting too: the list is only a convenience
        return []
    return [Path(entry) for entry in entries if isinstance(entry, str)][:RECENT_LIMIT]


def with_recent(files: list[Path], opened: Path, limit: int = RECENT_LIMIT) -> list[Path]:
    """``opened`` moved to the front, without duplicates.

    >>> [str(p) for p in with_recent([Path("/a.bvh"), Path("/b.bvh")], Path("/b.bvh"))]
    ['/b.bvh', '/a.bvh']
    """
    return ([opened] + [f for f in files if f != opened])[:limit]


def remember(opened: Path, store: Path | None = None) -> list[Path]:
    """Add a file to the list on disk; failing to write it is not worth an error."""
    store = store or recent_file()
    files = with_recent(load_recent(store), Path(opened).resolve())
    try:
        store.parent.mkdir(parents=True, exist_ok=True)
        temporary = store.with_name(store.name + ".part")
        temporary.write_text(json.dumps({"files": [str(f) for f in files]}, indent=1) + "\n", encoding="utf-8")
        temporary.replace(store)
    except OSError:
        pass
    return files
