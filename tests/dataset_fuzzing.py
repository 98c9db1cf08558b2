"""Seeded hostile datasets: folders of mutated motion files among entries no reader can open,
run through ``validate`` and ``convert`` of the folder, and the checks every run must pass.

A case is a folder built by ``random.Random(f"{base_seed}:dataset:{case}")``: a few seed files
(mutated or not, see :mod:`fuzzing`) and one to three hostile entries (a loop of symbolic
links, a fifo, a socket, a dangling link, an unreadable file, a folder named like a motion
file, a link to a parent folder), some in sub-folders. The run must end with exit code 0 or 1
within the time bound, print one JSON record per line with no internal error, give every
hostile file its own error record, change nothing under the input folder and leave no
temporary file in the output folder. Used by tests/test_hostile_io.py (a few cases) and
bench/fuzz_readers.py ``--datasets N`` (many more).
"""

from __future__ import annotations

import contextlib
import io
import json
import os
import random
import shutil
import socket
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from fuzzing import Seed, mutate
from tui_mocap.cli import main

MOTION_SUFFIXES = (".bvh", ".htr", ".bva", ".asf", ".amc", ".ask", ".BVH")


def _loop(folder: Path, name: str) -> bool:
    (folder / name).symlink_to(f"{name}.other{Path(name).suffix}")
    (folder / f"{name}.other{Path(name).suffix}").symlink_to(name)
    return True


def _self_loop(folder: Path, name: str) -> bool:
    (folder / name).symlink_to(name)
    return True


def _fifo(folder: Path, name: str) -> bool:
    os.mkfifo(folder / name)
    return True


def _socket(folder: Path, name: str) -> bool:
    path = folder / name
    if len(os.fsencode(path)) >= 100:  # the kernel's limit on a socket's path
        return _fifo(folder, name)
    with socket.socket(socket.AF_UNIX) as bound:
        bound.bind(str(path))
    return True


def _dangling(folder: Path, name: str) -> bool:
    (folder / name).symlink_to("no such take" + Path(name).suffix)
    return True


def _unreadable(folder: Path, name: str) -> bool:
    """Without permission, or (as root, who reads anything) the reading process's own memory (EIO)."""
    if os.geteuid() != 0:
        (folder / name).write_text("HIERARCHY\n")
        (folder / name).chmod(0)
    else:
        (folder / name).symlink_to("/proc/self/mem")
    return True


def _folder_named_like_a_file(folder: Path, name: str) -> bool:
    (folder / name).mkdir()
    return False  # walked into, not a file: no record of its own


def _link_to_a_parent(folder: Path, name: str) -> bool:
    (folder / name).symlink_to("..", target_is_directory=True)
    return False  # a link to a folder is not followed, so no loop and no record


HOSTILE: dict[str, Callable[[Path, str], bool]] = {
    "loop": _loop, "self-loop": _self_loop, "fifo": _fifo, "socket": _socket, "dangling": _dangling,
    "unreadable": _unreadable, "folder named like a file": _folder_named_like_a_file, "link to a parent": _link_to_a_parent,
}


@dataclass
class DatasetOutcome:
    case: int
    command: list[str]
    entries: list[str]  # what the case holds, e.g. "fifo sub/x.htr", "mutated a/horse.bvh (truncate ...)"
    seconds: float
    result: str  # "ok" or "failed"
    detail: str = ""


def build_case(rng: random.Random, seeds: list[Seed], folder: Path) -> tuple[list[str], list[str]]:
    """Fill ``folder``; what it holds, and the hostile files (relative paths) that must be error records."""
    entries: list[str] = []
    must_fail: list[str] = []
    places = ["", "sub", "sub/deeper", "other"]
    for number in range(rng.randint(1, 3)):
        seed = rng.choice(seeds)
        where = folder / rng.choice(places) / f"s{number}"
        where.mkdir(parents=True, exist_ok=True)
        data, done = mutate(seed.data, rng) if rng.random() < 0.6 else (seed.data, [])
        for name, content in seed.beside.items():
            (where / name).write_bytes(content)
        (where / seed.name).write_bytes(data)
        entries.append(f"{'mutated' if done else 'seed'} {where.relative_to(folder) / seed.name} {'; '.join(done)}".rstrip())
    for number in range(rng.randint(1, 3)):
        kind = rng.choice(list(HOSTILE))
        if kind == "unreadable" and os.geteuid() == 0 and any(e.startswith("unreadable") for e in entries):
            kind = "fifo"  # as root every unreadable entry links to one file, which a run reads once
        place = folder / rng.choice(places)
        place.mkdir(parents=True, exist_ok=True)
        name = f"h{number}{rng.choice(MOTION_SUFFIXES)}"
        if HOSTILE[kind](place, name):
            must_fail.append(str((place / name).relative_to(folder)))
        entries.append(f"{kind} {(place / name).relative_to(folder)}")
    return entries, must_fail


def snapshot(folder: Path) -> dict[str, str | bytes]:
    """What every entry under ``folder`` is, and holds: nothing may change it. Only ``lstat``
    and reads of regular files, so no fifo is opened and no link followed."""
    seen: dict[str, str | bytes] = {}
    for top, folders, files in os.walk(folder):
        for name in folders + files:
            path = Path(top) / name
            relative = str(path.relative_to(folder))
            if path.is_symlink():
                seen[relative] = "link to " + os.readlink(path)
            elif path.is_dir():
                seen[relative] = "folder"
            elif path.is_file() and os.access(path, os.R_OK):
                seen[relative] = path.read_bytes()
            else:
                seen[relative] = f"special {os.lstat(path).st_mode:o}"
    return seen


def _run_main(arguments: list[str], timeout: float) -> tuple[int | None, str, str, float]:
    """``main(arguments)`` in a thread, its standard output and error captured; None if it outlived ``timeout``."""
    out, err = io.StringIO(), io.StringIO()
    box: list[int] = []

    def run() -> None:
        with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
            try:
                box.append(main(arguments))
            except BaseException as error:  # noqa: BLE001 - the very thing being looked for
                err.write(f"Traceback: {type(error).__name__}: {error}")
                box.append(-1)

    start = time.perf_counter()
    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    thread.join(timeout)
    return (box[0] if box else None), out.getvalue(), err.getvalue(), time.perf_counter() - start


def check_run(code: int | None, out: str, err: str, folder: Path, must_fail: list[str], output: Path | None,
              timeout: float) -> str | None:
    """What is wrong with a run over a hostile folder, or None."""
    if code is None:
        return f"still running after {timeout:g} s"
    if code not in (0, 1):
        return f"exit code {code}: {err[:300]}"
    if "internal error" in out + err or "Traceback" in err:
        return f"an internal error: {(out + err)[-400:]}"
    try:
        records = [json.loads(line) for line in out.splitlines()]
    except json.JSONDecodeError:
        return f"a line that is not a JSON record: {out[:300]}"
    by_path = {str(Path(r["path"]).relative_to(folder)): r for r in records}
    for entry in must_fail:
        record = by_path.get(entry)
        if record is None or record["status"] != "error":
            return f"{entry}: expected an error record, found {record}"
        if ":0:0:" in record["message"] or ".tmp" in record["message"]:
            return f"{entry}: a message with a made-up position or a temporary name: {record['message']}"
    if output is not None and output.exists():
        left = [str(p) for p in output.rglob("*") if p.name.endswith(".tmp") or p.name.endswith(".old")]
        if left:
            return f"temporary files left behind: {left[:5]}"
    return None


def run_dataset_case(seeds: list[Seed], case: int, base_seed: int, scratch: Path, timeout: float,
                     two_jobs_every: int = 10) -> DatasetOutcome:
    """Build case ``case`` in ``scratch`` (emptied first), run it and check it."""
    rng = random.Random(f"{base_seed}:dataset:{case}")
    shutil.rmtree(scratch, ignore_errors=True)
    folder = scratch / "takes"
    folder.mkdir(parents=True)
    entries, must_fail = build_case(rng, seeds, folder)
    jobs = "2" if case % two_jobs_every == 0 else "1"
    output = scratch / "out" if rng.random() < 0.5 else None
    command = ["convert", str(folder), "-o", str(output)] if output else ["validate", str(folder)]
    command += ["--jobs", jobs, "--json"]
    before = snapshot(folder)
    code, out, err, seconds = _run_main(command, timeout)
    problem = check_run(code, out, err, folder, must_fail, output, timeout)
    if problem is None and code is not None and snapshot(folder) != before:
        problem = "the input folder changed"
    shown = [command[0], "DIR"] + (["-o", "OUT"] if output else []) + ["--jobs", jobs, "--json"]
    return DatasetOutcome(case, shown, entries, seconds, "failed" if problem else "ok", problem or "")


def run_dataset_cases(seeds: list[Seed], cases: int, base_seed: int, scratch: Path, timeout: float) -> list[DatasetOutcome]:
    """Cases ``0 .. cases-1``; one in ten with two processes."""
    return [run_dataset_case(seeds, case, base_seed, scratch / "case", timeout) for case in range(cases)]


def describe_dataset(outcome: DatasetOutcome) -> str:
    return (f"dataset case {outcome.case} ({' '.join(outcome.command)}; {', '.join(outcome.entries)}): "
            f"{outcome.result} in {outcome.seconds:.3f} s {outcome.detail}")
