"""Skeleton templates: the built-in ones shipped with the package and the user's own.

A template is a SKELETON.json listing joints in the order the user is prompted to place
them. The user's templates live in ``$TUI_MOCAP_TEMPLATES`` if set, otherwise in
``$XDG_CONFIG_HOME/tui-mocap/templates`` (``~/.config/tui-mocap/templates``).
"""

from __future__ import annotations

import os
import re
from importlib import resources
from pathlib import Path

from .skeleton_definition import SkeletonDefinition, placement_prompt
from .skeleton_json import parse_skeleton_json, read_skeleton, write_skeleton

TEMPLATE_NAMES = ("horse", "dog", "biped")
_TEMPLATE_NAME = re.compile(r"[A-Za-z0-9][A-Za-z0-9_.-]*")


def user_template_folder() -> Path:
    explicit = os.environ.get("TUI_MOCAP_TEMPLATES")
    if explicit:
        return Path(explicit)
    config = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(config) / "tui-mocap" / "templates"


def template_names() -> list[str]:
    """Built-in templates first, then the user's, alphabetically."""
    folder = user_template_folder()
    own = sorted(p.stem for p in folder.glob("*.json")) if folder.is_dir() else []
    return list(TEMPLATE_NAMES) + [name for name in own if name not in TEMPLATE_NAMES]


def load_template(name: str) -> SkeletonDefinition:
    """A template by name.

    >>> load_template("horse").names[:3]
    ['pelvis', 'spine', 'withers']
    """
    if name in TEMPLATE_NAMES:
        source = resources.files(__package__).joinpath("templates", f"{name}.json")
        return parse_skeleton_json(source.read_text(encoding="utf-8"), f"templates/{name}.json")
    path = user_template_folder() / f"{name}.json"
    if not _TEMPLATE_NAME.fullmatch(name) or not path.exists():
        raise KeyError(f"no template {name!r}; known: {', '.join(template_names())}")
    return read_skeleton(path)


def template_name_problem(name: str) -> str | None:
    """Why a user's template cannot be called ``name`` (None: it can).

    >>> template_name_problem("my_horse") is None, template_name_problem("horse")
    (True, "'horse' is a built-in template; choose another name")
    """
    if not _TEMPLATE_NAME.fullmatch(name):
        return f"a template name is letters, digits, '_', '-' or '.', got {name!r}"
    if name in TEMPLATE_NAMES:
        return f"{name!r} is a built-in template; choose another name"
    return None


def user_template_path(name: str) -> Path:
    return user_template_folder() / f"{name}.json"


def save_user_template(definition: SkeletonDefinition, name: str) -> Path:
    """Save a skeleton as a template of the user's; returns where it went."""
    problem = template_name_problem(name)
    if problem is not None:
        raise ValueError(problem)
    path = user_template_path(name)
    write_skeleton(SkeletonDefinition(definition.joints, definition.rotation_order, name), path)
    return path


def placement_prompts(definition: SkeletonDefinition) -> list[str]:
    """The prompts, in placement order, for placing every joint of a template.

    >>> placement_prompts(load_template("biped"))[:2]
    ['place: hips', 'place: spine']
    """
    return [placement_prompt(name) for name in definition.names]
