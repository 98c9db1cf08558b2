"""A seeded mutator of motion, label and skeleton files, and the one check every case must pass.

A case is a seed file (generated or from the corpus), one to three mutations drawn by a
``random.Random(f"{seed}:{case}")`` and the reader that takes the file. The reader must
either return a motion whose values and frame time are finite and sane, or raise a
:class:`~tui_mocap.errors.MotionFileError`; anything else (a traceback, a hang) is a bug.
Used by tests/test_fuzz_readers.py (a few hundred cases) and bench/fuzz_readers.py (many more).
"""

from __future__ import annotations

import random
import re
import tempfile
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from tui_mocap import load
from tui_mocap.annotation.skeleton_json import format_skeleton_json, read_skeleton
from tui_mocap.errors import MotionFileError
from tui_mocap.formats.acclaim import motion_to_acclaim
from tui_mocap.formats.amc import format_amc
from tui_mocap.formats.asf import format_asf
from tui_mocap.formats.bvh import format_bvh
from tui_mocap.formats.dlc_csv import format_dlc_csv, read_dlc_csv
from tui_mocap.formats.text import is_frame_time
from tui_mocap.motion import Motion

DATA = Path(__file__).parent / "data"
CORPUS = Path(__file__).resolve().parent.parent.parent / "shared" / "corpus"


@dataclass(frozen=True)
class Seed:
    """A file to mutate: ``name`` is what it is written as, ``beside`` other files it needs."""

    name: str
    data: bytes
    reader: str = "load"  # "load" (motion files), "skeleton" (SKELETON.json), "labels" (CSV alone)
    beside: dict[str, bytes] = field(default_factory=dict)


# ---------------------------------------------------------------- seeds


def generated_seeds() -> list[Seed]:
    """The procedural horse in every format we write, the BVA/ASK/HTR fixtures, labels and a skeleton."""
    from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

    horse = trotting_horse(frames=6)
    asf, amc = motion_to_acclaim(horse, name="horse")
    asf_text = format_asf(asf).encode()
    view = orthographic_view(trotting_horse(frames=4, turn_degrees=30), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    names = view.definition.names
    labels = format_dlc_csv(names, view.points, np.ones(view.points.shape[:2]), [f"img{n}.png" for n in range(view.points.shape[0])])
    skeleton = format_skeleton_json(view.definition).encode()
    return [
        Seed("horse.bvh", format_bvh(horse).encode()),
        Seed("horse.asf", asf_text),
        Seed("horse.amc", format_amc(amc, asf, frame_time=horse.frame_time).encode(), beside={"horse.asf": asf_text}),
        Seed("two_segments.bva", (DATA / "two_segments.bva").read_bytes()),
        Seed("standing.ask", (DATA / "standing.ask").read_bytes()),
        Seed("leg.htr", (DATA / "leg.htr").read_bytes()),
        Seed("labels.csv", labels.encode(), beside={"SKELETON.json": skeleton}),
        Seed("SKELETON.json", skeleton, reader="skeleton"),
    ]


def corpus_seeds(max_bytes: int = 12_000) -> list[Seed]:
    """Corpus files no larger than ``max_bytes`` (none when the corpus is absent)."""
    if not CORPUS.exists():
        return []
    seeds = []
    for path in sorted(CORPUS.rglob("*")):
        suffix = path.suffix.lower()
        if not path.is_file() or path.stat().st_size > max_bytes or suffix not in (".bvh", ".asf", ".amc", ".csv"):
            continue
        if suffix == ".amc":
            asf = next((p for p in (path.with_suffix(".asf"), path.parent / f"{path.stem.split('_')[0]}.asf") if p.exists()), None)
            if asf is None:
                continue
            seeds.append(Seed(path.name, path.read_bytes(), beside={path.stem + ".asf": asf.read_bytes()}))
        elif suffix == ".csv":
            if path.name.startswith("CollectedData"):  # DeepLabCut's layout; other CSVs are not ours to read
                seeds.append(Seed(path.name, path.read_bytes(), reader="labels"))
        else:
            seeds.append(Seed(path.name, path.read_bytes()))
    return seeds


# ---------------------------------------------------------------- mutations

_NUMBER = re.compile(rb"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")
_UNICODE_DIGITS = ["²", "³", "¹", "٣", "۵", "߃", "३", "๓", "０", "𝟘", "①", "Ⅻ"]
_EXTREME_NUMBERS = ["1e308", "-1e308", "1e309", "1e-320", "4.9e-324", str(2**64), str(2**63), str(10**15 + 1),
                    "1e12", "1.0000001e12", "-0", "0", "00000000000000000000001", "1e-7", "3601", "-1"]
_NON_FINITE = ["nan", "NaN", "-nan", "inf", "-inf", "Infinity", "-Infinity", "1e999"]
_GARBAGE = [b"\x00", b"\r", b"\r\n", b"\t", b"\xff\xfe", b"\xef\xbb\xbf", b"\xe2\x80\xa8", b" ", b"\n\n\n", b"#", b":", b"{", b"}",
            b"[", b"]", b",", b'"', b"(", b")", b"End Site", b"JOINT", b"MOTION", b"begin", b"end", b"[Header]", b"root"]


def _number_span(rng: random.Random, data: bytes) -> tuple[int, int] | None:
    """A number of ``data`` near a random place: O(1) expected, whatever the file's size."""
    match = _NUMBER.search(data, rng.randrange(len(data) + 1)) or _NUMBER.search(data)
    return match.span() if match else None


def _replace_number(rng: random.Random, data: bytes, text: str) -> bytes:
    span = _number_span(rng, data)
    if span is None:
        return data + text.encode()
    return data[:span[0]] + text.encode() + data[span[1]:]


def unicode_digit(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    span = _number_span(rng, data)
    digit = rng.choice(_UNICODE_DIGITS)
    if span is None:
        return data + digit.encode(), f"unicode digit {digit!r} appended"
    digits = [n for n in range(*span) if data[n:n + 1].isdigit()]
    at = rng.choice(digits)
    return data[:at] + digit.encode() + data[at + 1:], f"unicode digit {digit!r} at byte {at}"


def huge_digits(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    count = rng.choice([400, 4301, 5000, 20_000])
    return _replace_number(rng, data, "9" * count), f"a number of {count} digits"


def extreme_number(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    text = rng.choice(_EXTREME_NUMBERS)
    return _replace_number(rng, data, text), f"a number replaced by {text}"


def non_finite(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    text = rng.choice(_NON_FINITE)
    return _replace_number(rng, data, text), f"a number replaced by {text}"


def deep_nesting(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    depth = rng.choice([100, 3000])
    opener, closer = rng.choice([(b"[", b"]"), (b"{", b"}"), (b"{\n", b"}\n"), (b'{"a": ', b"}"),
                                 (b"JOINT j\n{\nOFFSET 0 1 0\nCHANNELS 1 Zrotation\n", b"}\n")])
    insert = opener * depth + (closer * depth if rng.random() < 0.5 else b"")
    at = _line_start(rng, data)
    return data[:at] + insert + data[at:], f"{depth} levels of {opener[:12]!r} at byte {at}"


def huge_cell(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    size = rng.choice([129, 200, 1024]) * 1024
    filler = rng.choice([b"x", b"1", b" ", b","])
    cell = b'"' + filler * size + b'"' if rng.random() < 0.5 else filler * size
    at = rng.randrange(len(data) + 1)
    return data[:at] + cell + data[at:], f"{size // 1024} KiB of {filler!r} at byte {at}"


def delete_span(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    start = rng.randrange(len(data) + 1)
    stop = min(len(data), start + rng.choice([1, 2, 8, 64, 1024]))
    return data[:start] + data[stop:], f"bytes {start}-{stop} deleted"


def duplicate_span(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    start = rng.randrange(len(data) + 1)
    stop = min(len(data), start + rng.choice([1, 16, 256, 4096]))
    return data[:stop] + data[start:stop] + data[stop:], f"bytes {start}-{stop} doubled"


def truncate(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    at = rng.randrange(len(data) + 1)
    return data[:at], f"truncated at byte {at}"


def insert_garbage(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    piece = rng.choice(_GARBAGE) if rng.random() < 0.7 else bytes(rng.randrange(256) for _ in range(rng.randrange(1, 9)))
    at = rng.randrange(len(data) + 1)
    return data[:at] + piece + data[at:], f"{piece!r} inserted at byte {at}"


def swap_lines(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    lines = data.split(b"\n")
    if len(lines) < 2:
        return data, "no lines to swap"
    a, b = rng.randrange(len(lines)), rng.randrange(len(lines))
    lines[a], lines[b] = lines[b], lines[a]
    return b"\n".join(lines), f"lines {a + 1} and {b + 1} swapped"


def replace_token(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """A word of the file put where another was: keywords in the wrong place."""
    tokens = list(re.finditer(rb"\S+", data[:20_000]))
    if len(tokens) < 2:
        return data, "no tokens"
    target, source = rng.choice(tokens), rng.choice(tokens)
    return data[:target.start()] + source.group() + data[target.end():], f"token at byte {target.start()} replaced by {source.group()[:20]!r}"


def huge_count(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """A count or frame number (a number alone on its line or after a label) made enormous."""
    matches = list(re.finditer(rb"(?m)(?:^|[:\s])(\d+)[ \t\r]*$", data[:50_000]))
    text = rng.choice([str(2**64), str(10**15), "999999999", "0"])
    if not matches:
        return _replace_number(rng, data, text), f"a number replaced by {text}"
    match = rng.choice(matches)
    return data[:match.start(1)] + text.encode() + data[match.end(1):], f"count at byte {match.start(1)} set to {text}"


MUTATIONS = [
    unicode_digit, huge_digits, extreme_number, non_finite, deep_nesting, huge_cell, delete_span,
    duplicate_span, truncate, insert_garbage, swap_lines, replace_token, huge_count,
]


def _line_start(rng: random.Random, data: bytes) -> int:
    at = data.rfind(b"\n", 0, rng.randrange(len(data) + 1))
    return at + 1


Mutation = Callable[[random.Random, bytes], tuple[bytes, str]]


def mutate(data: bytes, rng: random.Random, mutations: list[Mutation] | None = None,
           rounds: int | None = None) -> tuple[bytes, list[str]]:
    """``data`` after ``rounds`` (default: one to three) mutations drawn from ``mutations``, and what they did."""
    done = []
    for _ in range(rounds or rng.choice([1, 1, 1, 2, 3])):
        data, what = rng.choice(mutations or MUTATIONS)(rng, data)
        done.append(what)
    return data, done


# ---------------------------------------------------------------- running a case


@dataclass
class Outcome:
    seed: str
    case: int
    mutations: list[str]
    seconds: float
    result: str  # "read", "refused" or "failed"
    detail: str = ""


def read_seed(seed: Seed, path: Path) -> object:
    if seed.reader == "skeleton":
        return read_skeleton(path)
    if seed.reader == "labels":
        return read_dlc_csv(path)
    options = {"skeleton": path.parent / "SKELETON.json"} if path.suffix == ".csv" else {}
    return load(path, **options)


def _motion_problem(result: object) -> str | None:
    """What a successfully read motion must never hold: values or a frame time no writer can write back."""
    if not isinstance(result, Motion):
        return None
    if not np.isfinite(result.values).all():
        return "the motion holds non-finite values"
    if not is_frame_time(result.frame_time):
        return f"the frame time is {result.frame_time!r}"
    offsets = [j.offset for j in result.skeleton.joints] + [s.offset for s in result.skeleton.end_sites]
    if offsets and not np.isfinite(offsets).all():
        return "an offset is not finite"
    return None


def run_case(seed: Seed, case: int, base_seed: int, folder: Path, timeout: float,
             only: list[Mutation] | None = None, rounds: int | None = None) -> Outcome:
    """Mutate ``seed`` deterministically for ``(base_seed, case)`` (``only`` and ``rounds`` as in
    :func:`mutate`) and read it in a thread."""
    rng = random.Random(f"{base_seed}:{seed.name}:{case}")
    data, mutations = mutate(seed.data, rng, only, rounds)
    for name, content in seed.beside.items():
        (folder / name).write_bytes(content)
    path = folder / seed.name
    path.write_bytes(data)
    box: list[tuple[str, str]] = []

    def read() -> None:
        try:
            problem = _motion_problem(read_seed(seed, path))
            box.append(("failed", problem) if problem else ("read", ""))
        except MotionFileError as error:
            box.append(("refused", str(error)))
        except BaseException as error:  # noqa: BLE001 - the very thing being looked for
            box.append(("failed", f"{type(error).__name__}: {str(error)[:300]}"))

    start = time.perf_counter()
    thread = threading.Thread(target=read, daemon=True)
    thread.start()
    thread.join(timeout)
    seconds = time.perf_counter() - start
    if thread.is_alive():
        return Outcome(seed.name, case, mutations, seconds, "failed", f"still running after {timeout:g} s")
    result, detail = box[0]
    return Outcome(seed.name, case, mutations, seconds, result, detail)


def run_cases(seeds: list[Seed], cases_per_seed: int, base_seed: int = 0, timeout: float = 30.0,
              isolate: bool = False) -> list[Outcome]:
    """Every case of every seed; ``isolate`` runs each in a child process that is killed at the
    timeout (a case that hangs inside C code holding the GIL would stall a thread-run loop)."""
    outcomes = []
    case_runner = run_isolated_case if isolate else run_case
    with tempfile.TemporaryDirectory(prefix="tui-mocap-fuzz-") as scratch:
        for number, seed in enumerate(seeds):
            folder = Path(scratch) / str(number)
            folder.mkdir()
            outcomes.extend(case_runner(seed, case, base_seed, folder, timeout) for case in range(cases_per_seed))
    return outcomes


def run_isolated_case(seed: Seed, case: int, base_seed: int, folder: Path, timeout: float) -> Outcome:
    """:func:`run_case` in a forked child, killed if it outlives ``timeout``."""
    import multiprocessing

    context = multiprocessing.get_context("fork")
    results = context.SimpleQueue()
    child = context.Process(target=lambda: results.put(run_case(seed, case, base_seed, folder, timeout)), daemon=True)
    start = time.perf_counter()
    child.start()
    child.join(timeout + 5)
    if child.is_alive():
        child.kill()
        child.join()
        rng = random.Random(f"{base_seed}:{seed.name}:{case}")
        _, mutations = mutate(seed.data, rng)
        return Outcome(seed.name, case, mutations, time.perf_counter() - start, "failed", f"killed after {timeout + 5:g} s")
    if results.empty():
        return Outcome(seed.name, case, [], time.perf_counter() - start, "failed", f"the child died (exit code {child.exitcode})")
    return results.get()


def describe(outcome: Outcome) -> str:
    return (f"{outcome.seed} case {outcome.case} ({'; '.join(outcome.mutations)}): {outcome.result} "
            f"in {outcome.seconds:.3f} s {outcome.detail}")

