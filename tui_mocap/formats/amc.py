"""Acclaim Motion Capture (AMC): the per-frame half of ASF/AMC, read against its skeleton.

An AMC file is a header (``:FULLY-SPECIFIED``, ``:DEGREES`` or ``:RADIANS``, ``#`` comments)
and then numbered frames, each a frame number line followed by one line per bone:
the bone's name and its values in the order of the bone's ``dof`` (the root's ``order``).
Files laid out regularly (the same bones in the same order every frame, as every CMU file
is) are checked and read by numpy in one pass; anything else goes through a line-by-line parser
that also pinpoints errors.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np

from ..errors import AmcError
from ..motion import Motion
from .acclaim import CMU_FRAME_TIME, AcclaimConversionError, acclaim_to_motion, motion_to_acclaim
from .acclaim_model import ROOT_NAME, ROTATION_DOFS, AmcMotion, AsfSkeleton
from .asf import format_asf, read_asf_skeleton
from ..atomic import NotAFileError, atomic_write_files, refuse_special
from .text import (
    MAX_ROW_CHARS, MAX_WHOLE_NUMBER, describe_bad_number, floats_or_none, is_frame_time, is_number, overlong_line_message,
    read_text, tokens_with_columns, whole_number, whole_number_expected,
)


def _header_lines(text: str) -> tuple[list[str], int]:
    """The header's lines (blank, ``#`` comments, ``:`` keywords) and where the motion lines start.

    >>> _header_lines(":DEGREES\\n# note\\n1\\nroot 0 0 0\\n")
    ([':DEGREES', '# note'], 16)
    """
    header: list[str] = []
    offset = 0
    while offset < len(text):
        end = text.find("\n", offset)
        end = len(text) if end < 0 else end
        line = text[offset:end]
        stripped = line.strip()
        if stripped and not stripped.startswith(("#", ":")):
            return header, offset
        header.append(line)
        offset = end + 1
    return header, len(text)


_FRAME_TIME_COMMENT = re.compile(r"#\s*frame time:?\s*(\S+)", re.IGNORECASE)


def frame_time_comment(lines: list[str]) -> float | None:
    """The frame time of a ``# frame time SECONDS`` header comment (as tui-mocap writes), if any.

    >>> frame_time_comment(["# frame time 0.0166667", ":DEGREES"])
    0.0166667
    >>> frame_time_comment([":DEGREES"]) is None
    True
    """
    for line in lines:
        match = _FRAME_TIME_COMMENT.match(line.strip())
        if match and is_number(match.group(1)) and is_frame_time(float(match.group(1))):
            return float(match.group(1))
    return None


def _is_ascii_whole(text: str) -> bool:
    """A frame number line of the fast path: ASCII digits only (``str.isdigit`` takes '²' too).

    >>> _is_ascii_whole("12"), _is_ascii_whole("\u00b2"), _is_ascii_whole("")
    (True, False, False)
    """
    return text.isascii() and text.isdigit()


def _dof_counts(skeleton: AsfSkeleton) -> dict[str, int]:
    return {ROOT_NAME: len(skeleton.root_order)} | {bone.name: len(bone.dof) for bone in skeleton.bones}


def _parse_regular_body(body: str, skeleton: AsfSkeleton) -> AmcMotion | None:
    """Parse the motion lines ``body`` if they are laid out regularly, else None.

    Regular: a frame number line, then the same bone lines in the same order in every frame,
    no comments, no blank lines. The bytes are checked line by line at once (frame lines,
    each line's bone name and count of values), the names are blanked out, and every number
    is read by one ``np.fromstring``.
    """
    body = body.rstrip()
    if not body or "#" in body:
        return None
    try:
        data = body.encode("latin-1")
    except UnicodeEncodeError:
        return None
    raw = np.frombuffer(data, dtype=np.uint8)
    newlines = np.flatnonzero(raw == 10)
    line_starts = np.concatenate([[0], newlines + 1])
    # Frame number lines start with a digit (bone names do not), and hold nothing else.
    first_bytes = raw[line_starts]
    frame_lines = np.flatnonzero((first_bytes >= 48) & (first_bytes <= 57))
    count = line_starts.size
    if not frame_lines.size or frame_lines[0] != 0:
        return None
    per_frame = int(frame_lines[1]) if frame_lines.size > 1 else count
    if count % per_frame or not np.array_equal(frame_lines, np.arange(0, count, per_frame)):
        return None
    frames = count // per_frame
    ends = np.concatenate([newlines, [raw.size]])
    if not all(_is_ascii_whole(body[start:end].strip()) for start, end in zip(line_starts[::per_frame].tolist(), ends[::per_frame].tolist())):
        return None
    counts = _dof_counts(skeleton)
    names = [body[line_starts[slot]:ends[slot]].split(" ", 1)[0] for slot in range(1, per_frame)]
    if len(set(names)) != len(names) or any(name not in counts for name in names):
        return None
    listed = set(names)
    if any(dofs and name not in listed for name, dofs in counts.items()):
        return None  # missing bones: an error or a warning, which the line parser gives
    expected_tokens = np.tile(np.array([1] + [1 + counts[name] for name in names]), frames)
    if not _tokens_per_line_are(raw, line_starts, expected_tokens):
        return None
    line_starts = line_starts.reshape(frames, per_frame)
    blanked = raw.copy()
    for slot, name in enumerate(names, start=1):
        prefix = (name + " " if counts[name] else name).encode("latin-1")
        where = line_starts[:, slot, None] + np.arange(len(prefix))
        if where[-1, -1] >= raw.size or not (raw[where] == np.frombuffer(prefix, dtype=np.uint8)).all():
            return None
        blanked[where] = 32
    numbers = floats_or_none(blanked.tobytes())
    width = 1 + sum(counts[name] for name in names)
    if numbers is None or numbers.size != frames * width:
        return None
    table = numbers.reshape(frames, width)
    if table[:, 0].max() > MAX_WHOLE_NUMBER:
        return None  # the line parser says which frame number is out of range
    values: dict[str, np.ndarray] = {}
    column = 1
    for name in names:
        if counts[name]:
            values[name] = table[:, column:column + counts[name]].copy()
            column += counts[name]
    root = values.pop(ROOT_NAME)
    return AmcMotion(root, values, table[:, 0].astype(np.int64))


def _tokens_per_line_are(raw: np.ndarray, line_starts: np.ndarray, expected: np.ndarray) -> bool:
    """Whether line ``i`` of the bytes ``raw`` (lines start at ``line_starts``) holds ``expected[i]``
    whitespace-separated tokens: the first token of each line must start on that line, and the
    token before it on an earlier one.
    """
    blank = raw <= 32
    token_start = ~blank
    token_start[1:] &= blank[:-1]
    starts = np.flatnonzero(token_start)
    if starts.size != int(expected.sum()):
        return False
    first = np.concatenate([[0], np.cumsum(expected)[:-1]])
    return bool((starts[first] >= line_starts).all() and (starts[first[1:] - 1] < line_starts[1:]).all())


class _LineParser:
    """The general parser: any bone order, comments anywhere, missing bones; exact error locations."""

    def __init__(self, path: str | Path, lines: list[str], skeleton: AsfSkeleton, fully_specified: bool, warnings: list[str]) -> None:
        self.path = path
        self.lines = lines
        self.skeleton = skeleton
        self.counts = _dof_counts(skeleton)
        self.fully_specified = fully_specified
        self.warnings = warnings

    def error(self, line: int, column: int, message: str, found: str | None = None, expected: str | None = None) -> AmcError:
        return AmcError(self.path, line, column, message, found=found, expected=expected)

    def parse(self, start: int) -> AmcMotion:
        frames: list[dict[str, list[float]]] = []
        frame_lines: list[int] = []
        frame_numbers: list[int] = []
        known = ", ".join(list(self.counts)[:8]) + (", ..." if len(self.counts) > 8 else "")
        for index in range(start, len(self.lines)):
            if len(self.lines[index]) > MAX_ROW_CHARS:  # before splitting: a megabyte row would be a million tokens
                raise self.error(index + 1, MAX_ROW_CHARS + 1, overlong_line_message(len(self.lines[index]), MAX_ROW_CHARS),
                                 expected=f"a line of at most {MAX_ROW_CHARS:,} characters")
            code = self.lines[index].split("#", 1)[0]
            tokens = tokens_with_columns(code)
            if not tokens:
                continue
            number = index + 1
            first, first_column = tokens[0]
            if len(tokens) == 1 and first.isdigit():  # any Unicode digit: a frame number was meant
                frame_number = whole_number(first)
                if frame_number is None:
                    raise self.error(number, first_column, "expected a frame number", found=first, expected=whole_number_expected())
                frames.append({})
                frame_lines.append(number)
                frame_numbers.append(frame_number)
                continue
            if first.startswith(":"):
                raise self.error(number, first_column, "header keyword inside the motion data", found=first, expected="a bone name or a frame number")
            if not frames:
                raise self.error(number, first_column, "expected a frame number", found=first, expected="a whole number")
            if first not in self.counts:
                raise self.error(number, first_column, "bone not in the skeleton", found=first, expected=f"one of {known}")
            if first in frames[-1]:
                raise self.error(number, first_column, f"bone {first!r} appears twice in frame {frame_numbers[-1]}", found=first, expected="each bone once per frame")
            expected_count = self.counts[first]
            given = tokens[1:]
            if len(given) != expected_count:
                column = given[expected_count][1] if len(given) > expected_count else len(code.rstrip()) + 1
                raise self.error(number, column, f"bone {first!r} takes {expected_count} values but {len(given)} are given",
                                 found=f"{len(given)} values", expected=f"{expected_count} values ({self._dof_text(first)})")
            row = []
            for text, column in given:
                if not is_number(text):
                    raise self.error(number, column, f"{describe_bad_number(text)}, expected a number", found=text, expected="a finite number")
                row.append(float(text))
            frames[-1][first] = row
        if not frames:
            raise self.error(len(self.lines), 1, "no frames in the motion data", expected="a frame number line")
        return self._assemble(frames, frame_lines, frame_numbers)

    def _dof_text(self, name: str) -> str:
        if name == ROOT_NAME:
            return " ".join(self.skeleton.root_order)
        return " ".join(self.skeleton.bone(name).dof)

    def _assemble(self, frames: list[dict[str, list[float]]], frame_lines: list[int], frame_numbers: list[int]) -> AmcMotion:
        count = len(frames)
        arrays = {name: np.zeros((count, dofs)) for name, dofs in self.counts.items() if dofs or name == ROOT_NAME}
        missing = 0
        for f, frame in enumerate(frames):
            for name, array in arrays.items():
                row = frame.get(name)
                if row is None:
                    if self.fully_specified:
                        raise self.error(frame_lines[f], 1, f"frame {frame_numbers[f]} lacks bone {name!r} (the file is :FULLY-SPECIFIED)",
                                         found=f"frame {frame_numbers[f]}", expected=f"a line for {name}")
                    missing += 1
                    continue
                array[f] = row
        if missing:
            self.warnings.append(f"{missing} bone line(s) missing from frames were read as the base pose (zeros)")
        root = arrays.pop(ROOT_NAME)
        return AmcMotion(root, arrays, np.array(frame_numbers, dtype=np.int64))


def parse_amc(text: str, skeleton: AsfSkeleton, path: str | Path = "<string>", warnings: list[str] | None = None) -> AmcMotion:
    """Parse AMC text against ``skeleton``; angles are returned in degrees."""
    warnings = [] if warnings is None else warnings
    header, offset = _header_lines(text)
    start = len(header)
    keywords = {line.strip().split()[0].upper() for line in header if line.strip().startswith(":")}
    radians = ":RADIANS" in keywords or (":DEGREES" not in keywords and skeleton.angle_unit == "rad")
    fully_specified = ":FULLY-SPECIFIED" in keywords
    if offset >= len(text):
        line_count = text.count("\n") + 1
        raise AmcError(path, line_count, 1, "no frames in the motion data", expected="a frame number line")
    motion = _parse_regular_body(text[offset:], skeleton)
    if motion is None:
        motion = _LineParser(path, text.split("\n"), skeleton, fully_specified, warnings).parse(start)
    steps = np.diff(motion.frame_numbers)
    if steps.size and not (steps == 1).all():
        at = int(np.flatnonzero(steps != 1)[0])
        warnings.append(f"frame numbers are not consecutive (frame {motion.frame_numbers[at]} is followed by {motion.frame_numbers[at + 1]}); frames are read in file order")
    if radians:
        _radians_to_degrees(motion, skeleton)
    return motion


def _radians_to_degrees(motion: AmcMotion, skeleton: AsfSkeleton) -> None:
    root_rotations = [n for n, token in enumerate(skeleton.root_order) if token.startswith("R")]
    motion.root[:, root_rotations] = np.degrees(motion.root[:, root_rotations])
    for name, values in motion.bones.items():
        rotations = [n for n, dof in enumerate(skeleton.bone(name).dof) if dof in ROTATION_DOFS]
        values[:, rotations] = np.degrees(values[:, rotations])


def find_skeleton(amc_path: Path, explicit: Path | None = None) -> Path:
    """The ASF that goes with ``amc_path``: ``explicit``, else a same-stem .asf, else the CMU
    subject's (``01_01.amc`` -> ``01.asf``), else the only .asf in the folder."""
    if explicit is not None:
        if not explicit.exists():  # a folder or a fifo is refused by the reader, saying what it is
            raise AmcError(explicit, 0, 0, "skeleton file not found", expected="an existing .asf file")
        return explicit
    folder = amc_path.parent
    candidates = [folder / f"{amc_path.stem}.asf", folder / f"{amc_path.stem}.ASF"]
    if "_" in amc_path.stem:
        subject = amc_path.stem.split("_", 1)[0]
        candidates += [folder / f"{subject}.asf", folder / f"{subject}.ASF"]
    for candidate in candidates:
        if candidate.is_file():
            return candidate
    in_folder = sorted(p for p in folder.iterdir() if p.suffix.lower() == ".asf" and p.is_file()) if folder.is_dir() else []
    if len(in_folder) == 1:
        return in_folder[0]
    reason = f"{len(in_folder)} .asf files in its folder" if in_folder else "no .asf file in its folder"
    raise AmcError(amc_path, 0, 0, f"cannot tell which skeleton this motion uses ({reason}); pass --skeleton FILE.asf",
                   expected=f"{amc_path.stem}.asf beside it, or --skeleton")


# ---------------------------------------------------------------- writing


def format_amc(motion: AmcMotion, skeleton: AsfSkeleton, precision: int = 6, frame_time: float = CMU_FRAME_TIME) -> str:
    """AMC text, :FULLY-SPECIFIED and in degrees, bones in the skeleton's depth-first order.

    AMC has no frame rate; a ``# frame time`` comment keeps it for :func:`frame_time_comment`.
    """
    names = [ROOT_NAME] + [name for name in skeleton.depth_first() if skeleton.bone(name).dof]
    arrays = [motion.root] + [motion.bones.get(name, np.zeros((motion.frame_count, len(skeleton.bone(name).dof)))) for name in names[1:]]
    value = f"%.{precision}f"
    frame_format = "%d\n" + "\n".join(name + "".join(" " + value for _ in range(array.shape[1])) for name, array in zip(names, arrays))
    table = np.round(np.concatenate(arrays, axis=1), precision) + 0.0  # +0.0 turns -0 into 0
    numbers = motion.frame_numbers.tolist()
    header = f"# AMC file written by tui-mocap\n# frame time {frame_time:.9g}\n:FULLY-SPECIFIED\n:DEGREES\n"
    return header + "".join(frame_format % (number, *row) + "\n" for number, row in zip(numbers, table.tolist()))


def read_amc(path: str | Path, skeleton: str | Path | None = None) -> Motion:
    """An AMC motion with the skeleton ``find_skeleton`` picks (``skeleton`` overrides)."""
    path = Path(path)
    asf_path = find_skeleton(path, Path(skeleton) if skeleton is not None else None)
    warnings: list[str] = []
    asf = read_asf_skeleton(asf_path, warnings)
    text = read_text(path, AmcError)
    values = parse_amc(text, asf, path, warnings)
    frame_time = frame_time_comment(_header_lines(text[:4096])[0]) or CMU_FRAME_TIME
    motion = acclaim_to_motion(asf, values, frame_time, warnings=warnings)
    motion.source = path
    motion.format = "asf/amc"
    return motion


def write_amc(motion: Motion, path: str | Path, precision: int = 6, force: bool = False,
              skeleton_out: str | Path | None = None) -> None:
    """Write the frames to ``path`` and the skeleton to the same-stem .asf beside it (where
    :func:`find_skeleton` looks first), or to ``skeleton_out``.

    The .asf was not named by the user, and may be the skeleton of other takes (CMU's
    ``01.asf`` serves every ``01_*.amc``): one that exists and differs is an error unless
    ``force``; one that is the same is left as it is. The pair is written all or nothing.
    """
    path = Path(path)
    if motion.frame_count == 0:  # an AMC without frames is refused by every reader, ours too
        raise AmcError(path, 0, 0, "cannot write AMC: the motion has no frames, and an AMC file holds at least one")
    asf_path = Path(skeleton_out) if skeleton_out is not None else path.with_suffix(".asf")
    try:
        skeleton, values = motion_to_acclaim(motion, name=path.stem)
    except AcclaimConversionError as exc:
        raise AmcError(path, 0, 0, f"cannot write AMC: {exc}") from None
    asf_bytes = format_asf(skeleton, precision).encode("utf-8")
    amc_bytes = format_amc(values, skeleton, precision, motion.frame_time).encode("utf-8")
    refuse_special_outputs(path, asf_path)
    old = _existing_bytes(asf_path)
    if old == asf_bytes:
        atomic_write_files([(path, amc_bytes)])
        return
    if old is not None and not force and skeleton_out is None:
        raise AmcError(asf_path, 0, 0, f"exists and differs from the skeleton of {path.name}; not replaced, since other "
                                       "takes may use it: pass --force to replace it, or --skeleton-out FILE.asf to "
                                       "write the skeleton elsewhere", expected="a new .asf name, or --force")
    atomic_write_files([(asf_path, asf_bytes), (path, amc_bytes)])


def refuse_special_outputs(*paths: Path) -> None:
    """A located error for an output that is a device, a fifo or a folder."""
    for target in paths:
        try:
            refuse_special(target)
        except NotAFileError as error:
            raise AmcError(target, 0, 0, str(error.strerror)) from None


def _existing_bytes(path: Path) -> bytes | None:
    try:
        return path.read_bytes()
    except FileNotFoundError:
        return None
    except OSError as error:  # unreadable: certainly not known to be the same
        return str(error).encode()
