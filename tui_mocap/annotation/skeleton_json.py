"""SKELETON.json: reading and writing skeleton definitions (docs/skeleton-json.md)::

    {"joints": [{"name": "withers", "parent": null},
                {"name": "neck", "parent": "withers", "length": 0.8}],
     "rotation_order": "ZXY"}

Errors name the line and column of the joint at fault.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from ..bounded_input import JsonInputError, loads_bounded_json, read_regular_file
from ..errors import SkeletonFileError
from .skeleton_definition import BENDS, DEFAULT_ROTATION_ORDER, SIDES, JointSpec, SkeletonDefinition, definition_problem


# Bone lengths beyond this are not measurements; refusing them keeps the reconstruction's
# least squares and SVD away from overflow (a 1e308 length made them fail or spin for minutes).
MAX_LENGTH = 1e12


def definition_to_dict(definition: SkeletonDefinition) -> dict:
    joints = []
    for joint in definition.joints:
        entry: dict = {"name": joint.name, "parent": joint.parent}
        if joint.length is not None:
            entry["length"] = joint.length
        if joint.rotation_order is not None:
            entry["rotation_order"] = joint.rotation_order
        if joint.bend is not None:
            entry["bend"] = joint.bend
        if joint.length_measured:
            entry["length_measured"] = True
        if joint.side is not None:
            entry["side"] = joint.side
        joints.append(entry)
    data: dict = {"joints": joints, "rotation_order": definition.rotation_order}
    if definition.name:
        data["name"] = definition.name
    return data


def format_skeleton_json(definition: SkeletonDefinition) -> str:
    """SKELETON.json text: one joint per line, so diffs stay readable."""
    data = definition_to_dict(definition)
    lines = ",\n".join("    " + json.dumps(j, ensure_ascii=False) for j in data["joints"])
    head = f'  "name": {json.dumps(data["name"], ensure_ascii=False)},\n' if "name" in data else ""
    return "{\n" + head + f'  "rotation_order": "{data["rotation_order"]}",\n  "joints": [\n{lines}\n  ]\n}}\n'


def definition_from_dict(data: object, path: str | Path = "<skeleton>", locate=None) -> SkeletonDefinition:
    """Build a definition from parsed JSON; ``locate(joint_index)`` gives (line, column)
    for error messages (joint_index -1: the whole document)."""
    locate = locate or (lambda index: (0, 0))

    def fail(index: int, message: str, expected: str | None = None) -> SkeletonFileError:
        line, column = locate(index)
        return SkeletonFileError(path, line, column, message, expected=expected)

    if not isinstance(data, dict):
        raise fail(-1, 'expected an object {"joints": [...]}')
    unknown = sorted(set(data) - {"joints", "rotation_order", "name"})
    if unknown:
        raise fail(-1, f"unknown key {unknown[0]!r}, expected joints, rotation_order or name")
    raw_joints = data.get("joints")
    if not isinstance(raw_joints, list):
        raise fail(-1, 'expected "joints": a list of {"name": ..., "parent": ...}')
    joints = []
    for index, entry in enumerate(raw_joints):
        if not isinstance(entry, dict):
            raise fail(index, f"joint {index + 1}: expected an object with name and parent")
        extra = sorted(set(entry) - {"name", "parent", "length", "length_measured", "rotation_order", "bend", "side"})
        if extra:
            raise fail(index, f"joint {index + 1}: unknown key {extra[0]!r}, expected name, parent, length, "
                              "length_measured, rotation_order, bend or side")
        name, parent, length = entry.get("name"), entry.get("parent"), entry.get("length")
        if not isinstance(name, str):
            raise fail(index, f"joint {index + 1}: expected \"name\": a string")
        if parent is not None and not isinstance(parent, str):
            raise fail(index, f"joint {name!r}: expected \"parent\": a joint name or null")
        if length is not None and (isinstance(length, bool) or not isinstance(length, (int, float))
                                   or not 0 < length <= MAX_LENGTH or not math.isfinite(length)):
            raise fail(index, f"joint {name!r}: expected \"length\": a positive number up to {MAX_LENGTH:g}")
        measured = entry.get("length_measured", False)
        if not isinstance(measured, bool):
            raise fail(index, f"joint {name!r}: expected \"length_measured\": true or false", expected="true or false")
        if measured and length is None:
            raise fail(index, f"joint {name!r}: \"length_measured\" needs a \"length\"")
        order = entry.get("rotation_order")
        bend = entry.get("bend")
        if bend is not None and bend not in BENDS:
            raise fail(index, f"joint {name!r}: expected \"bend\": \"forward\" or \"backward\"", expected="forward or backward")
        side = entry.get("side")
        if side is not None and side not in SIDES:
            raise fail(index, f"joint {name!r}: expected \"side\": \"left\" or \"right\", got {json.dumps(side)[:40]}",
                       expected="left or right")
        joints.append(JointSpec(name, parent, None if length is None else float(length), order, bend, measured, side))
    order = data.get("rotation_order", DEFAULT_ROTATION_ORDER)
    name = data.get("name")
    candidate = SkeletonDefinition.__new__(SkeletonDefinition)
    object.__setattr__(candidate, "joints", tuple(joints))
    object.__setattr__(candidate, "rotation_order", order)
    problem = definition_problem(candidate)
    if problem is not None:
        raise fail(problem[0], problem[1])
    for index, joint in enumerate(joints):
        children = sum(other.parent == joint.name for other in joints)
        if joint.bend is not None and children != 1:
            raise fail(index, f"joint {joint.name!r}: bend needs exactly one child joint (a hinge), it has {children}")
    return SkeletonDefinition(tuple(joints), order, name if isinstance(name, str) else None)


def parse_skeleton_json(text: str, path: str | Path = "<skeleton>") -> SkeletonDefinition:
    """Parse SKELETON.json text; errors name the line and column.

    >>> parse_skeleton_json('{"joints": [{"name": "a", "parent": null}, {"name": "b", "parent": "a"}]}').names
    ['a', 'b']
    >>> parse_skeleton_json('{"joints": [{"name": "a", "parent": null},\\n {"name": "b", "parent": "c"}]}')
    Traceback (most recent call last):
    ...
    tui_mocap.errors.SkeletonFileError: <skeleton>:2:2: error: joint 'b': parent 'c' must be a joint listed before it
    """
    try:
        data = loads_bounded_json(text)
    except json.JSONDecodeError as error:
        raise SkeletonFileError(path, error.lineno, error.colno, f"invalid JSON: {error.msg}") from None
    except JsonInputError as error:
        raise SkeletonFileError(path, *line_and_column(text, error.offset), f"refused JSON: {error.message}") from None
    starts = joint_offsets(text)

    def locate(index: int) -> tuple[int, int]:
        offset = starts[index] if 0 <= index < len(starts) else 0
        return line_and_column(text, offset)

    return definition_from_dict(data, path, locate)


def read_skeleton(path: str | Path) -> SkeletonDefinition:
    path = Path(path)
    try:
        text = read_regular_file(path, SkeletonFileError, "skeleton file").decode("utf-8")
    except UnicodeDecodeError as error:
        raise SkeletonFileError(path, 0, 0, f"not UTF-8 text ({error.reason})") from None
    return parse_skeleton_json(text, path)


def write_skeleton(definition: SkeletonDefinition, path: str | Path) -> None:
    from ..atomic import atomic_write_text

    atomic_write_text(Path(path), format_skeleton_json(definition))


def line_and_column(text: str, offset: int) -> tuple[int, int]:
    """1-based line and column of a character offset.

    >>> line_and_column("ab\\ncd", 4)
    (2, 2)
    """
    line = text.count("\n", 0, offset) + 1
    return line, offset - (text.rfind("\n", 0, offset) + 1) + 1


def joint_offsets(text: str) -> list[int]:
    """Character offset of every element of the top-level ``"joints"`` list (empty when
    the text is not an object holding such a list), so errors can point at a joint.

    >>> joint_offsets('{"x": 1, "joints": [ {"name": "a"}, {"name": "b"}]}')
    [21, 36]
    """
    decoder = json.JSONDecoder()

    def skip(i: int) -> int:
        while i < len(text) and text[i] in " \t\r\n":
            i += 1
        return i

    try:
        i = skip(0)
        if text[i] != "{":
            return []
        i = skip(i + 1)
        while i < len(text) and text[i] != "}":
            key, i = decoder.raw_decode(text, i)
            i = skip(skip(i) + 1)  # past ':'
            if key == "joints" and text[i] == "[":
                offsets = []
                i = skip(i + 1)
                while text[i] != "]":
                    offsets.append(i)
                    _, i = decoder.raw_decode(text, i)
                    i = skip(i)
                    if text[i] == ",":
                        i = skip(i + 1)
                return offsets
            _, i = decoder.raw_decode(text, i)
            i = skip(i)
            if text[i] == ",":
                i = skip(i + 1)
    except (ValueError, IndexError):
        pass
    return []
