"""The mutations of bench/fuzz_projects.py: each family changes one part of a copied project
folder (project.json, markup.npz's arrays or bytes, history.npz, the lock, or a file made a
fifo, a folder or a link out of the folder), drawn from a seeded ``random.Random``, and says
what it did and whether the format refuses it."""

from __future__ import annotations

import io
import json
import os
import random
import shutil
import zipfile
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path


@dataclass
class Case:
    number: int
    family: str
    mutations: list[str] = field(default_factory=list)
    must_refuse: bool = False  # a mutation the format refuses was applied


HOSTILE_STRINGS = ["../../../../etc/passwd", "/etc/passwd", "frames/../../outside.png", "", "frames/frame_000001.png",
                   "cache/../..", "..", "markup.npz/../../x"]
HOSTILE_NUMBERS = [10**18, -1, 100000, 2**63, 1e300, float("nan"), float("inf"), -0.0, 0, 1.5, True, "12", None]


def _json_paths(data, path=()):
    yield path
    if isinstance(data, dict):
        for key, value in data.items():
            yield from _json_paths(value, path + (key,))
    elif isinstance(data, list):
        for n, value in enumerate(data):
            yield from _json_paths(value, path + (n,))


def _set(data, path, value):
    for key in path[:-1]:
        data = data[key]
    if value is _DELETE:
        del data[path[-1]]
    else:
        data[path[-1]] = value


_DELETE = object()


def mutate_document(folder: Path, rng: random.Random, case: Case) -> None:
    path = folder / "project.json"
    data = json.loads(path.read_text())
    kind = rng.choice(["value", "value", "value", "delete", "frames", "file", "cache", "bigstring", "bytes", "nesting"])
    if kind == "value":
        where = rng.choice([p for p in _json_paths(data) if p])
        value = rng.choice(HOSTILE_NUMBERS + HOSTILE_STRINGS + [[], {}, [1, 2], {"x": 1}])
        _set(data, where, value)
        case.mutations.append(f"project.json {'.'.join(map(str, where))} = {value!r}"[:120])
        if where and where[-1] == "index" and isinstance(value, int) and not isinstance(value, bool) and value >= 4:
            case.must_refuse = True  # past the source's frames
    elif kind == "delete":
        where = rng.choice([p for p in _json_paths(data) if p])
        _set(data, where, _DELETE)
        case.mutations.append(f"project.json del {'.'.join(map(str, where))}")
    elif kind == "frames":
        how = rng.choice(["duplicate", "reverse", "past"])
        frames = data["frames"]
        if how == "duplicate":
            frames.insert(1, dict(frames[1]))
        elif how == "reverse":
            frames.reverse()
        else:
            frames[-1]["index"] = data["source"]["frame_count"] + rng.choice([0, 10, 10**6, 10**18])
        case.must_refuse = True
        case.mutations.append(f"project.json frames {how}")
    elif kind == "file":
        where = rng.choice([("frames", rng.randrange(len(data["frames"])), "file"), ("markup", "file")])
        value = rng.choice(HOSTILE_STRINGS[:3] + ["history.npz", "project.lock"])
        _set(data, where, value)
        case.must_refuse = True
        case.mutations.append(f"project.json {'.'.join(map(str, where))} = {value!r}")
    elif kind == "cache":
        value = rng.choice(["/tmp", "../outside", "..", "frames", "cache/../../x"])
        data["cache"] = {"folder": value}
        case.must_refuse = True
        case.mutations.append(f"project.json cache.folder = {value!r}")
    elif kind == "bigstring":
        size = rng.choice([50, 20, 5]) * 2**20
        data["editor"]["joint"] = "x" * size
        case.must_refuse = size > 8 * 2**20
        case.mutations.append(f"project.json editor.joint = {size >> 20} MB string")
    elif kind == "nesting":
        case.mutations.append("project.json 5000 levels of nesting")
    if kind == "nesting":
        path.write_text('{"future": ' + "[" * 5000 + "]" * 5000 + ", " + json.dumps(data, indent=1)[1:])
    elif kind == "bytes":
        raw = bytearray(path.read_bytes())
        for _ in range(rng.randint(1, 8)):
            raw[rng.randrange(len(raw))] = rng.randrange(256)
        path.write_bytes(bytes(raw))
        case.mutations.append("project.json bytes flipped")
    else:
        path.write_text(json.dumps(data, indent=1, allow_nan=True))


def _arrays(path: Path) -> dict:
    import numpy as np

    with np.load(path, allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def mutate_markup_arrays(folder: Path, rng: random.Random, case: Case) -> None:
    import numpy as np

    path = folder / "markup.npz"
    arrays = _arrays(path)
    kind = rng.choice(["points", "index", "confidence", "codes", "revision", "dtype", "shape", "drop", "text"])
    if kind == "points":
        value = rng.choice([1e300, np.inf, -np.inf, np.nan, 1e12])
        if value == 1e12:
            arrays["points"] = arrays["points"] * 1e12
        else:
            arrays["points"] = arrays["points"].copy()
            arrays["points"][rng.randrange(arrays["points"].shape[0]), rng.randrange(arrays["points"].shape[1])] = value
        case.must_refuse = True
        case.mutations.append(f"markup.npz points {'x 1e12' if value == 1e12 else f'= {value}'}")
    elif kind == "index":
        index = arrays["frame_index"].copy()
        how = rng.choice(["1e18", "past", "duplicate", "unsorted", "negative"])
        if how == "1e18":
            index[-1] = 10**18
        elif how == "past":
            index[-1] = 100000
        elif how == "duplicate":
            index[1] = index[0]
        elif how == "unsorted":
            index = index[::-1].copy()
        else:
            index[0] = -5
        arrays["frame_index"] = index
        case.must_refuse = True
        case.mutations.append(f"markup.npz frame_index {how}")
    elif kind == "confidence":
        value = rng.choice([2.0, np.nan, -1.0, np.inf])
        arrays["confidence"] = arrays["confidence"].copy()
        arrays["confidence"][0, rng.randrange(arrays["confidence"].shape[1])] = value
        case.must_refuse = True
        case.mutations.append(f"markup.npz confidence = {value}")
    elif kind == "codes":
        name = rng.choice(["visibility", "source", "depth_signs"])
        arrays[name] = arrays[name].copy()
        arrays[name][0, 0] = rng.choice([7, -3, 127])
        case.must_refuse = True
        case.mutations.append(f"markup.npz {name} out of range")
    elif kind == "revision":
        arrays["revision"] = rng.choice([np.array("12"), np.array(1.5), np.array([1, 2]), np.array(2**62)])
        case.mutations.append(f"markup.npz revision = {arrays['revision']!r}")
        case.must_refuse = arrays["revision"].dtype.kind not in "iu" or arrays["revision"].shape != ()
    elif kind == "dtype":
        name = rng.choice(list(arrays))
        arrays[name] = arrays[name].astype(rng.choice(["U3", "f2", "c16", "i8", "S4", "bool"]), copy=True) \
            if arrays[name].dtype.kind != "U" else np.array(123)
        case.mutations.append(f"markup.npz {name} as {arrays[name].dtype}")
    elif kind == "shape":
        name = rng.choice(list(arrays))
        value = arrays[name]
        arrays[name] = rng.choice([value.reshape(-1), value[..., :1] if value.ndim else value, np.zeros((0,) + value.shape[1:],
                                   value.dtype), np.stack([value, value])])
        case.mutations.append(f"markup.npz {name} reshaped {value.shape} -> {arrays[name].shape}")
    elif kind == "drop":
        name = rng.choice(list(arrays))
        del arrays[name]
        case.mutations.append(f"markup.npz without {name}")
    else:
        name = rng.choice(["skeleton", "extra", "format"])
        arrays[name] = np.array(rng.choice(["{", "[]", "x" * 100000, '{"joints": 5}', "null", "[" * 3000]))
        case.mutations.append(f"markup.npz {name} text mangled")
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())


def _rewrite_npy_header(raw: bytes, rng: random.Random, case: Case, file_name: str) -> bytes:
    """A member's .npy header claiming another shape or dtype than the bytes it holds."""
    source = zipfile.ZipFile(io.BytesIO(raw))
    names = source.namelist()
    target = rng.choice(names)
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w", zipfile.ZIP_STORED) as sink:
        for name in names:
            data = source.read(name)
            if name == target:
                claim = rng.choice([(10**7, 29, 2), (2**40,), (4, 29, 2**30), (10**18,), (3, 29)])
                descr = rng.choice(["'<f8'", "'|O'", "'<i8'", "'<U100000000'", "'|b1'"])
                header = "{'descr': %s, 'fortran_order': False, 'shape': %r, }" % (descr, claim)
                header = header.ljust(118) + "\n"
                data = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode() + data[128:]
                case.mutations.append(f"{file_name} {name} header claims {descr} {claim}")
            sink.writestr(name, data)
    return out.getvalue()


def mutate_file_bytes(path: Path, rng: random.Random, case: Case) -> None:
    raw = path.read_bytes()
    kind = rng.choice(["header", "header", "truncate", "flip", "npy", "empty", "zipbomb"])
    if kind == "header":
        raw = _rewrite_npy_header(raw, rng, case, path.name)
    elif kind == "truncate":
        raw = raw[: rng.randrange(len(raw))]
        case.mutations.append(f"{path.name} truncated to {len(raw)} bytes")
    elif kind == "flip":
        raw = bytearray(raw)
        for _ in range(rng.randint(1, 16)):
            raw[rng.randrange(len(raw))] = rng.randrange(256)
        raw = bytes(raw)
        case.mutations.append(f"{path.name} bytes flipped")
    elif kind == "npy":
        import numpy as np

        buffer = io.BytesIO()
        np.save(buffer, np.zeros((4, 29, 2)))
        raw = buffer.getvalue()
        case.mutations.append(f"{path.name} is really a .npy")
    elif kind == "zipbomb":
        out = io.BytesIO()
        with zipfile.ZipFile(out, "w", zipfile.ZIP_DEFLATED) as sink:
            sink.writestr("points.npy", b"\x93NUMPY\x01\x00v\x00" + b"{'descr': '<f8', 'fortran_order': False, "
                          b"'shape': (100000000,), }".ljust(117) + b"\n" + bytes(800_000_000 // 64))
        raw = out.getvalue()
        case.mutations.append(f"{path.name} a deflated member of 12 MB claiming 800 MB")
    else:
        raw = b""
        case.mutations.append(f"{path.name} empty")
    if path.name == "markup.npz" and kind != "flip":
        case.must_refuse = True
    path.write_bytes(raw)


def mutate_special(folder: Path, outside: Path, rng: random.Random, case: Case) -> None:
    """Fifos, links out of the folder, folders where files stand."""
    name = rng.choice(["markup.npz", "history.npz", "project.lock", "project.json", "cache", "frames",
                       "frames/frame_000001.png", "cache/camera_motion.npz"])
    target = folder / name
    kind = rng.choice(["fifo", "link-out", "folder"] if name not in ("cache", "frames") else ["link-out", "file"])
    if target.is_dir() and not target.is_symlink():
        shutil.rmtree(target)
    elif target.exists() or target.is_symlink():
        target.unlink()
    if kind == "fifo":
        os.mkfifo(target)
    elif kind == "folder":
        target.mkdir()
    elif kind == "file":
        target.write_bytes(b"not a folder")
    else:
        there = outside / name.replace("/", "_")
        if name in ("cache", "frames"):
            there.mkdir(exist_ok=True)
        elif not there.exists():
            there.write_bytes(b'{"secret": "outside the project"}\n')
        target.symlink_to(there)
    case.must_refuse = (kind == "link-out" and name not in ("project.lock",)) or name in ("markup.npz", "project.json")
    if name in ("cache/camera_motion.npz",) and kind != "link-out":
        case.must_refuse = False  # derived data: unreadable reads as absent
    case.mutations.append(f"{name} {kind}")


def mutate_lock(folder: Path, rng: random.Random, case: Case) -> None:
    text = rng.choice(['{"pid": "x"}', "", "\x00" * 100, json.dumps({"pid": 10**30, "host": "h", "command": "c", "since": "s"}),
                       "[" * 100000, "x" * 3_000_000])
    (folder / "project.lock").write_text(text)
    case.mutations.append(f"project.lock holds {text[:30]!r} ({len(text)} chars)")


def mutate_history(folder: Path, rng: random.Random, case: Case) -> None:
    import numpy as np

    path = folder / "history.npz"
    arrays = _arrays(path)
    header = json.loads(str(arrays["header"]))
    kind = rng.choice(["edits", "done", "index", "array"])
    if kind == "edits":
        header["edits"] = rng.choice([None, "x", [{"label": 1}], [{"patches": [{"field": "points", "index": [10**18]}]}]])
    elif kind == "done":
        header["done"] = rng.choice([-5, 10**18, "3", None])
    elif kind == "index":
        header["edits"] = [{"label": "move", "patches": [{"field": "points", "index": [[["slice", 0, 10**15, None]]]}],
                            "renamed": []}]
    else:
        arrays[rng.choice(list(arrays))] = np.zeros(rng.choice([(0,), (3, 3), (2, 2, 2)]))
    arrays["header"] = np.array(json.dumps(header))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())
    case.mutations.append(f"history.npz {kind}")


FAMILIES: dict[str, Callable] = {
    "document": lambda folder, outside, rng, case: mutate_document(folder, rng, case),
    "markup-arrays": lambda folder, outside, rng, case: mutate_markup_arrays(folder, rng, case),
    "markup-bytes": lambda folder, outside, rng, case: mutate_file_bytes(folder / "markup.npz", rng, case),
    "history": lambda folder, outside, rng, case: (mutate_history if rng.random() < 0.5 else
                                                   lambda f, r, c: mutate_file_bytes(f / "history.npz", r, c))(folder, rng, case),
    "special": mutate_special,
    "lock": lambda folder, outside, rng, case: mutate_lock(folder, rng, case),
}


def make_case(number: int, base_seed: int, base: Path, scratch: Path, only: str | None) -> tuple[Case, Path, Path]:
    rng = random.Random(f"{base_seed}:{number}")
    family = only or rng.choice(sorted(FAMILIES))
    case = Case(number, family)
    folder, outside = scratch / "horse.mocap", scratch / "outside"
    shutil.copytree(base, folder, symlinks=True)
    outside.mkdir()
    more = [rng.choice(sorted(FAMILIES)) for _ in range(0 if rng.random() < 0.7 else rng.randint(1, 2))]
    # A fifo or a link made by "special" goes last: the other mutations read the files they change.
    chain = sorted(dict.fromkeys([family] + more), key=lambda name: name == "special")
    for number_in_chain, name in enumerate(chain):
        try:
            FAMILIES[name](folder, outside, rng, case)
        except Exception:  # noqa: BLE001 - an earlier mutation left nothing this one can parse
            if name == family and number_in_chain == 0:
                raise
    return case, folder, outside
