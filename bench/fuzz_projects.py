"""Hostile project folders: seeded mutations of a real project, read by ``export`` and ``convert``.

    python bench/fuzz_projects.py [--cases N] [--seed S] [--timeout T] [--only FAMILY] [--against CHECKOUT]

The base project is the procedural horse of tests/markup_projects.py (4 grabbed frames, the
horse template placed on every frame). Each case copies it, applies one to three mutations
drawn by ``random.Random(f"{seed}:{case}")`` to project.json, markup.npz (its arrays and its
.npy headers), history.npz, project.lock, cache/ or frames/, and runs ``export --format
dlc-csv`` and ``convert`` on it in a forked child killed at ``--timeout``. Every case must end
in exit 0 or in a located error (``path: error: ...`` or ``path:line:col: error: ...``) and
leave every file of the folder, and the files its links point to, as they were. Counted:

- internal: ``internal error`` on standard error, a traceback, or a child that died
- hang: the child outlived the timeout
- changed: a file of the project (or a link's target outside it) changed
- accepted: a mutation the format refuses (a path out of the folder, a frame past the
  source, a confidence of 2, ...) and a command exited 0 anyway
- unlocated: a refusal whose message does not start with a file of the case
- 0:0: a refusal about a whole file that gives a fake position ``:0:0:``

``--against CHECKOUT`` runs the same cases, on the same base project, with the
``tui_mocap`` of another checkout (e.g. a worktree of main) first, and prints both side by
side. Exit 1 when this checkout has any internal error, hang, change or acceptance.
"""

from __future__ import annotations

import argparse
import hashlib
import io
import json
import os
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import zipfile
from collections import Counter
from collections.abc import Callable
from dataclasses import asdict, dataclass, field
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
COUNTS = ("cases", "accepted-ok", "refused", "internal", "hang", "changed", "accepted", "unlocated", "0:0")
FAILING = ("internal", "hang", "changed", "accepted")


@dataclass
class Case:
    number: int
    family: str
    mutations: list[str] = field(default_factory=list)
    must_refuse: bool = False  # a mutation the format refuses was applied


@dataclass
class Outcome:
    number: int
    family: str
    mutations: list[str]
    seconds: float
    flags: list[str]  # of COUNTS
    detail: str = ""


# ---------------------------------------------------------------- the base project

def build_base(folder: Path) -> Path:
    """The horse project with the horse template placed on every frame."""
    sys.path[:0] = [str(ROOT), str(ROOT / "tests")]
    from markup_projects import horse_project
    from test_project_document import place_everywhere

    from tui_mocap.markup_editor.session import MarkupSession

    project, _ = horse_project(folder, count=4)
    session = MarkupSession.open(project)
    session.apply_template("horse")
    place_everywhere(session)
    session.project.close()
    (project / "project.lock").write_text(json.dumps({"pid": 1, "host": "elsewhere", "command": "tui-mocap markup",
                                                     "since": "2026-12-15T20:00:00Z"}) + "\n")
    (project / "project.lock").unlink()  # a held lock refuses every case; mutations add their own
    (project / "cache").mkdir()
    return project


def _built_in(folder: Path) -> Path:
    """The base project built into ``folder`` itself (kept for later runs of the same cases)."""
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-build-") as scratch:
        built = build_base(Path(scratch))
        shutil.rmtree(folder)
        shutil.copytree(built, folder, symlinks=True)
    return folder


# ---------------------------------------------------------------- mutations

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


# ---------------------------------------------------------------- running a case

def fingerprint(*roots: Path) -> dict[str, str]:
    """Every entry under the roots: its kind, a link's target, a file's content hash."""
    seen = {}
    for root in roots:
        for dirpath, dirnames, filenames in os.walk(root):
            for name in dirnames + filenames:
                path = Path(dirpath) / name
                st = path.lstat()
                if path.is_symlink():
                    seen[str(path)] = "link " + os.readlink(path)
                elif path.is_file():
                    seen[str(path)] = hashlib.sha1(path.read_bytes()).hexdigest()
                elif path.is_dir():
                    seen[str(path)] = "dir"
                else:
                    seen[str(path)] = f"special {st.st_mode:o}"
    return seen


_LOCATED = re.compile(r"^(?P<path>.+?)(?P<position>:\d+:\d+)?: error: ")


def run_commands(folder: Path, out: Path) -> tuple[list[int], str]:
    """In the child: export then convert; their exit codes and standard error."""
    from tui_mocap.cli import main

    codes = [main(["export", str(folder), "--format", "dlc-csv", "-o", str(out / "labels.csv")]),
             main(["convert", str(folder), "-o", str(out / "motion.bvh")])]
    return codes, ""


def run_case(case: Case, folder: Path, outside: Path, timeout: float) -> Outcome:
    out = folder.parent / "out"
    out.mkdir()
    before = fingerprint(folder, outside)
    errors = folder.parent / "stderr.txt"
    result = folder.parent / "result.json"
    start = time.perf_counter()
    pid = os.fork()
    if pid == 0:  # the child: no return from here
        try:
            descriptor = os.open(errors, os.O_WRONLY | os.O_CREAT | os.O_TRUNC)
            os.dup2(descriptor, 2)
            null = os.open(os.devnull, os.O_WRONLY)
            os.dup2(null, 1)
            sys.stderr = open(2, "w", closefd=False)
            sys.stdout = open(1, "w", closefd=False)
            codes, _ = run_commands(folder, out)
            result.write_text(json.dumps(codes))
            sys.stderr.flush()
            os._exit(0)
        except BaseException as error:  # noqa: BLE001 - escaped the command's own handler
            try:
                sys.stderr.write(f"internal error: escaped: {type(error).__name__}: {error}\n")
                sys.stderr.flush()
            finally:
                os._exit(3)
    flags: list[str] = []
    detail = ""
    while True:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            break
        if time.perf_counter() - start > timeout:
            os.kill(pid, signal.SIGKILL)
            os.waitpid(pid, 0)
            flags.append("hang")
            detail = f"killed after {timeout:g} s"
            break
        time.sleep(0.005)
    seconds = time.perf_counter() - start
    text = errors.read_text(errors="replace") if errors.exists() else ""
    codes = json.loads(result.read_text()) if result.exists() else []
    if "hang" not in flags:
        if "internal error" in text or "Traceback" in text or len(codes) != 2 or any(c not in (0, 1) for c in codes):
            flags.append("internal")
            detail = next((line for line in text.splitlines() if "internal error" in line or "Error" in line), text[-300:])
        elif 1 in codes:
            flags.append("refused")
            lines = [line for line in text.splitlines() if ": error: " in line]
            first = lines[0] if lines else text.strip()[:300]
            match = _LOCATED.match(first)
            where = match and match.group("path")
            if not match or not (where.startswith(str(folder)) or where.startswith(str(out))):
                flags.append("unlocated")
            elif match.group("position") == ":0:0":
                flags.append("0:0")
            detail = first
        else:
            flags.append("accepted-ok")
        if case.must_refuse and 0 in codes:
            flags.append("accepted")
            detail = f"exit codes {codes}"
    if fingerprint(folder, outside) != before:
        flags.append("changed")
        after = fingerprint(folder, outside)
        detail += " changed: " + ", ".join(sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k)))[:300]
    return Outcome(case.number, case.family, case.mutations, seconds, flags, detail[:600])


def warm_up(base: Path) -> None:
    """Run both commands once on the unmutated base, so the forked children start with every
    module they import on use already loaded (a case then costs its own work only)."""
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-warm-") as scratch:
        folder = Path(scratch) / "horse.mocap"
        shutil.copytree(base, folder, symlinks=True)
        saved = sys.stdout, sys.stderr
        sys.stdout = sys.stderr = io.StringIO()
        try:
            run_commands(folder, Path(scratch))
        finally:
            sys.stdout, sys.stderr = saved


def run_all(base: Path, cases: int, base_seed: int, timeout: float, only: str | None, dry: bool = False,
            record: Path | None = None, numbers: list[int] | None = None) -> list[Outcome]:
    """Every case in turn; with ``record``, each outcome is appended to it as one JSON line
    as it ends (a long run stopped early still compares its first cases)."""
    outcomes = []
    if not dry:
        warm_up(base)
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-projects-") as scratch_root:
        for number in numbers if numbers is not None else range(cases):
            scratch = Path(scratch_root) / str(number)
            scratch.mkdir()
            case, folder, outside = make_case(number, base_seed, base, scratch, only)
            if dry:  # the mutations only
                outcomes.append(Outcome(case.number, case.family, case.mutations, 0.0, ["accepted-ok"]))
            else:
                outcomes.append(run_case(case, folder, outside, timeout))
            if record is not None:
                with record.open("a") as stream:
                    stream.write(json.dumps(asdict(outcomes[-1])) + "\n")
            shutil.rmtree(scratch, ignore_errors=True)
    return outcomes


# ---------------------------------------------------------------- reporting

def table(outcomes: list[Outcome]) -> dict[str, Counter]:
    rows: dict[str, Counter] = {}
    for outcome in outcomes:
        for key in (outcome.family, "all"):
            row = rows.setdefault(key, Counter())
            row["cases"] += 1
            row.update(outcome.flags)
    return rows


def print_table(label: str, rows: dict[str, Counter]) -> None:
    print(label)
    print(f"  {'family':<14}" + "".join(f"{name:>12}" for name in COUNTS))
    for family in sorted(rows, key=lambda f: (f == "all", f)):
        print(f"  {family:<14}" + "".join(f"{rows[family][name]:>12}" for name in COUNTS))


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--cases", type=int, default=2000, help="cases (default 2000)")
    parser.add_argument("--seed", type=int, default=0, help="base seed of the mutations (default 0)")
    parser.add_argument("--timeout", type=float, default=10.0, help="seconds before a case counts as hung (default 10)")
    parser.add_argument("--only", choices=sorted(FAMILIES), help="only this family of mutations")
    parser.add_argument("--against", metavar="CHECKOUT", type=Path, help="also run the same cases with this checkout's code")
    parser.add_argument("--base", type=Path, help="the base project's folder (built there when missing; default: a temporary one)")
    parser.add_argument("--json", type=Path, help="append every outcome to this file as it ends, one JSON line each")
    parser.add_argument("--baseline", type=Path, help="outcomes recorded earlier (--json) of the same cases, shown side by "
                        "side; with fewer recorded cases, both tables count only the cases both runs have")
    parser.add_argument("--summarize", type=Path, metavar="FILE",
                        help="run nothing: print the outcomes recorded in FILE (--json), with --baseline beside them")
    parser.add_argument("--case", type=int, action="append", help="run only this case number (repeatable): a failure again")
    parser.add_argument("--dry", action="store_true", help="make the cases without running them (checks the mutations)")
    parser.add_argument("--show", type=int, default=40, help="failures listed (default 40)")
    args = parser.parse_args()

    if args.summarize is not None:
        return summarize([Outcome(**json.loads(line)) for line in args.summarize.read_text().splitlines() if line.strip()],
                         args, f"recorded in {args.summarize}")
    sys.path.insert(0, str(ROOT))
    os.environ["PYTHONPATH"] = str(ROOT)
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-base-") as base_root:
        base = args.base if args.base and (args.base / "project.json").exists() else None
        if base is None:
            (args.base or Path(base_root)).mkdir(parents=True, exist_ok=True)
            base = build_base(args.base or Path(base_root)) if args.base is None else _built_in(args.base)
        other = None
        if args.against is not None:
            with tempfile.NamedTemporaryFile(suffix=".json") as record:
                command = [sys.executable, str(args.against.resolve() / "bench" / "fuzz_projects.py"), "--cases",
                           str(args.cases), "--seed", str(args.seed), "--timeout", str(args.timeout), "--base", str(base),
                           "--json", record.name, "--show", "0"]
                if not (args.against / "bench" / "fuzz_projects.py").exists():
                    command[1] = str(Path(__file__).resolve())  # a checkout without this script: run ours on its code
                    command.append("--code=" + str(args.against.resolve()))
                if args.only:
                    command += ["--only", args.only]
                subprocess.run(command, check=False, env={**os.environ, "PYTHONPATH": str(args.against.resolve())},
                               stdout=subprocess.DEVNULL)
                other = [Outcome(**json.loads(line)) for line in Path(record.name).read_text().splitlines() if line.strip()]
        start = time.perf_counter()
        if args.json:
            args.json.write_text("")
        outcomes = run_all(base, args.cases, args.seed, args.timeout, args.only, args.dry, args.json, args.case)
        elapsed = time.perf_counter() - start
    print(f"{len(outcomes)} cases, base seed {args.seed}, timeout {args.timeout:g} s: {elapsed:.1f} s "
          f"(median case {sorted(o.seconds for o in outcomes)[len(outcomes) // 2]:.2f} s)")
    if other is not None:
        print_table(f"against {args.against}:", table(other))
    return summarize(outcomes, args, f"this checkout ({ROOT})")


def summarize(outcomes: list[Outcome], args: argparse.Namespace, label: str) -> int:
    """The tables (beside the recorded ``--baseline``, on the cases both have) and the failures."""
    if args.baseline is not None:
        recorded = [Outcome(**json.loads(line)) for line in args.baseline.read_text().splitlines() if line.strip()]
        common = {o.number for o in recorded} & {o.number for o in outcomes}
        print_table(f"recorded in {args.baseline} ({len(common)} cases in common):",
                    table([o for o in recorded if o.number in common]))
        outcomes = [o for o in outcomes if o.number in common]
    print_table(label + ":", table(outcomes))
    failures = [o for o in outcomes if set(o.flags) & set(FAILING + ("unlocated",))]
    for failure in failures[: args.show]:
        print(f"{'/'.join(f for f in failure.flags if f in FAILING + ('unlocated',))} (--seed {args.seed}, case "
              f"{failure.number}): {'; '.join(failure.mutations)}: {failure.detail}")
    return 1 if any(set(o.flags) & set(FAILING) for o in outcomes) else 0


if __name__ == "__main__":
    if any(arg.startswith("--code=") for arg in sys.argv):
        code = next(arg for arg in sys.argv if arg.startswith("--code="))
        sys.argv.remove(code)
        ROOT = Path(code.split("=", 1)[1])  # noqa: F811 - the checkout whose tui_mocap runs the cases
    raise SystemExit(main())
