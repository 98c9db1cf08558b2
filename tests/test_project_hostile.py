"""A project folder is validated whole before use: every hostile case found by fuzzing
project folders (bench/fuzz_projects.py) is refused with a located error by ``export``,
``convert`` and ``markup``, never blocks, and changes no file of the folder (or outside it)."""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import sys
import zipfile
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest

from markup_projects import horse_project
from test_project_document import place_everywhere
from tui_mocap.cli import main
from tui_mocap.markup_editor.session import MarkupSession
from tui_mocap.project import LOCK_FILE, MARKUP_FILE, PROJECT_FILE, ProjectError, load_project
from tui_mocap.project.archive import ArrayHeader
from tui_mocap.project.load import MAX_PROJECT_BYTES

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "bench"))

from fuzz_projects import fingerprint  # noqa: E402  (the fuzzer's check that nothing changed)

HANG_SECONDS = 30  # any one command of a case; a blocked open would wait for ever


@pytest.fixture(scope="module")
def valid_project(tmp_path_factory) -> Path:
    """The horse, 4 frames of a 4-frame source, the horse template placed on every frame."""
    folder, _ = horse_project(tmp_path_factory.mktemp("base"), count=4)
    session = MarkupSession.open(folder)
    session.apply_template("horse")
    place_everywhere(session)
    session.project.close()
    return folder


def _arrays(path: Path) -> dict[str, np.ndarray]:
    with np.load(path, allow_pickle=False) as archive:
        return {name: archive[name] for name in archive.files}


def _rewrite(path: Path, change: Callable[[dict[str, np.ndarray]], None]) -> None:
    arrays = _arrays(path)
    change(arrays)
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    path.write_bytes(buffer.getvalue())


def _set_array(name: str, value: Callable[[np.ndarray], np.ndarray]) -> Callable[[Path, Path], Path]:
    def mutate(folder: Path, outside: Path) -> Path:
        _rewrite(folder / MARKUP_FILE, lambda arrays: arrays.__setitem__(name, value(arrays[name])))
        return folder / MARKUP_FILE
    return mutate


def _at_first(value: float) -> Callable[[np.ndarray], np.ndarray]:
    def change(array: np.ndarray) -> np.ndarray:
        array = array.copy()
        array.reshape(-1)[0] = value
        return array
    return change


def _document(change: Callable[[dict], None]) -> Callable[[Path, Path], Path]:
    def mutate(folder: Path, outside: Path) -> Path:
        data = json.loads((folder / PROJECT_FILE).read_text())
        change(data)
        (folder / PROJECT_FILE).write_text(json.dumps(data, indent=1))
        return folder / PROJECT_FILE
    return mutate


def _fifo(name: str) -> Callable[[Path, Path], Path]:
    def mutate(folder: Path, outside: Path) -> Path:
        (folder / name).unlink()
        os.mkfifo(folder / name)
        return folder / name
    return mutate


def _link_out(name: str, is_folder: bool = False) -> Callable[[Path, Path], Path]:
    def mutate(folder: Path, outside: Path) -> Path:
        target = outside / name.replace("/", "_")
        if is_folder:
            target.mkdir()
            if (folder / name).exists():
                shutil.rmtree(folder / name)
        else:
            target.write_text('{"secret": "a file outside the project"}\n')
            if os.path.lexists(folder / name):
                (folder / name).unlink()
        (folder / name).symlink_to(target)
        return folder / name
    return mutate


def _huge_header(folder: Path, outside: Path) -> Path:
    """``points`` claims 10 million rows (4.3 GiB) in a file of kilobytes."""
    path = folder / MARKUP_FILE
    source = zipfile.ZipFile(io.BytesIO(path.read_bytes()))
    out = io.BytesIO()
    with zipfile.ZipFile(out, "w") as sink:
        for name in source.namelist():
            data = source.read(name)
            if name == "points.npy":
                header = "{'descr': '<f8', 'fortran_order': False, 'shape': (10000000, 29, 2), }".ljust(117) + "\n"
                data = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode() + data[128:]
            sink.writestr(name, data)
    path.write_bytes(out.getvalue())
    return path


def _really_npy(folder: Path, outside: Path) -> Path:
    buffer = io.BytesIO()
    np.save(buffer, _arrays(folder / MARKUP_FILE)["points"])
    (folder / MARKUP_FILE).write_bytes(buffer.getvalue())
    return folder / MARKUP_FILE


def _big_string(folder: Path, outside: Path) -> Path:
    data = json.loads((folder / PROJECT_FILE).read_text())
    data["editor"]["joint"] = "x" * (50 * 2**20)
    (folder / PROJECT_FILE).write_text(json.dumps(data))
    return folder / PROJECT_FILE


def _frames(change: Callable[[list], None]) -> Callable[[Path, Path], Path]:
    return _document(lambda data: change(data["frames"]))


def _file_of_frame(value: str) -> Callable[[Path, Path], Path]:
    return _frames(lambda frames: frames[1].__setitem__("file", value))


# (case, mutation returning the file at fault, what the message says after "error: ", positioned in the file)
CASES: list[tuple[str, Callable[[Path, Path], Path], str, bool]] = [
    *[(f"{name} is a fifo", _fifo(name), "is a named pipe (fifo)", False)
      for name in (MARKUP_FILE, "history.npz", PROJECT_FILE, "frames/frame_000002.png")],
    ("markup.npz: a header claims 4.3 GiB", _huge_header, "$.points: its header claims float64 shaped (10000000, 29, 2)", False),
    ("markup.npz: a frame index of 1e18", _set_array("frame_index", lambda index: np.r_[index[:-1], 10**18]),
     "$.frame_index: expected source frames from 0 to 3, found 1000000000000000000", False),
    ("markup.npz: a frame past the source", _set_array("frame_index", lambda index: np.r_[index[:-1], 100000]),
     "$.frame_index: expected source frames from 0 to 3, found 100000", False),
    ("markup.npz: frames repeated", _set_array("frame_index", lambda index: np.r_[index[:1], index[:-1]]),
     "$.frame_index: expected source frame indices increasing, each once; row 1 is 0 after 0", False),
    *[(f"markup.npz: a point of {value}", _set_array("points", _at_first(value)),
       f"$.points: expected pixels of the 192x108 image (or within 10 image sizes of it; NaN where absent), found {value}", False)
      for value in (1e300, np.inf, -np.inf)],
    ("markup.npz: points scaled by 1e300", _set_array("points", lambda points: points * 1e300), "$.points: expected pixels", False),
    ("markup.npz: a typed depth of inf", _set_array("typed_depth", _at_first(np.inf)),
     "$.typed_depth: expected finite depths (NaN where not set), found inf at [0, 0]", False),
    *[(f"markup.npz: a confidence of {value}", _set_array("confidence", _at_first(value)),
       f"$.confidence: expected numbers from 0 to 1, found {value} at [0, 0]", False) for value in (2.0, np.nan, -0.5)],
    ("markup.npz: revision as a string", _set_array("revision", lambda revision: np.array(str(revision))),
     "$.revision: expected a whole number, found <U", False),
    ("markup.npz is really a .npy", _really_npy, "$: a single numpy array (.npy), not a mark-up file", False),
    ("markup.npz: points as objects", _set_array("points", lambda points: points.astype("U8")),
     "$.points: expected numbers shaped (4, 29, 2), found <U8", False),
    ("project.json: a 50 MB string", _big_string, f"over the {MAX_PROJECT_BYTES >> 20} MiB a project file may hold", False),
    *[(f"project.json: a frame's file {value}", _file_of_frame(value), f'$.frames[1].file: expected "frames/frame_000001.png"', True)
      for value in ("../../../../etc/passwd", "/etc/passwd", "frames/frame_000003.png")],
    ("project.json: a frame past the source", _frames(lambda frames: frames[-1].update(index=100000)),
     "$.frames[3].index: expected a whole number from 0 to 3, found 100000", True),
    ("project.json: frames repeated", _frames(lambda frames: frames.insert(1, dict(frames[1]))),
     "$.frames[2].index: expected frames sorted by index without duplicates: frame 1 repeats frame 1", True),
    ("project.json: frames unsorted", _frames(lambda frames: frames.reverse()),
     "$.frames[1].index: expected frames sorted by index without duplicates: frame 2 comes after frame 3", True),
    *[(f"project.json: cache folder {value}", _document(lambda data, value=value: data.__setitem__("cache", {"folder": value})),
       f'$.cache.folder: expected "cache" (derived data stays inside the project folder)', True)
      for value in ("../outside", "/tmp", "..")],
    ("project.json: mark-up file another one", _document(lambda data: data.__setitem__("markup", {"file": "history.npz"})),
     '$.markup.file: expected "markup.npz"', True),
    ("cache linked out of the folder", _link_out("cache", is_folder=True), "leads out of the project folder", False),
    ("a cached file linked out of the folder", _link_out("cache/camera_motion.npz"), "leads out of the project folder", False),
    ("a cached file is a fifo", lambda folder, outside: (os.mkfifo(folder / "cache" / "camera_motion.npz"),
                                                         folder / "cache" / "camera_motion.npz")[1],
     "is a named pipe (fifo)", False),
    ("frames linked out of the folder", _link_out("frames", is_folder=True), "leads out of the project folder", False),
    ("markup.npz linked out of the folder", _link_out(MARKUP_FILE), "leads out of the project folder", False),
    ("a frame linked out of the folder", _link_out("frames/frame_000001.png"), "leads out of the project folder", False),
    ("project.json linked out of the folder", _link_out(PROJECT_FILE), "leads out of the project folder", False),
]


def _alarm(signum, frame):
    raise TimeoutError(f"a command blocked for {HANG_SECONDS} s")


@pytest.mark.parametrize("mutate, message, positioned", [case[1:] for case in CASES], ids=[case[0] for case in CASES])
def test_a_hostile_project_is_refused_with_a_located_error_and_left_as_it_is(
        valid_project: Path, tmp_path: Path, capsys, mutate, message: str, positioned: bool) -> None:
    folder, outside = tmp_path / "horse.mocap", tmp_path / "outside"
    shutil.copytree(valid_project, folder, symlinks=True)
    (folder / "cache").mkdir(exist_ok=True)
    outside.mkdir()
    at_fault = mutate(folder, outside)
    before = fingerprint(folder, outside)
    previous = signal.signal(signal.SIGALRM, _alarm)
    try:
        for command in (["export", str(folder), "--format", "dlc-csv", "-o", str(tmp_path / "labels.csv")],
                        ["convert", str(folder), "-o", str(tmp_path / "motion.bvh")],
                        ["markup", str(folder)]):
            signal.alarm(HANG_SECONDS)
            code = main(command)
            signal.alarm(0)
            err = capsys.readouterr().err
            assert code == 1, (command[0], err)
            line = err.splitlines()[0]
            if positioned:  # a value of project.json: its line and column
                assert line.startswith(f"{at_fault}:") and ": error: " in line and not line.startswith(f"{at_fault}:0:0:"), line
                line_number = int(line[len(f"{at_fault}:"):].split(":")[0])
                assert line_number > 1, line
            else:  # a whole file, or an array of one: no made-up position
                assert line.startswith(f"{at_fault}: error: "), line
            assert message in line, line
            assert "internal error" not in err
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    assert fingerprint(folder, outside) == before
    assert not (tmp_path / "labels.csv").exists() and not (tmp_path / "motion.bvh").exists()


def test_the_valid_project_itself_exports_and_converts(valid_project: Path, tmp_path: Path) -> None:
    folder = tmp_path / "horse.mocap"
    shutil.copytree(valid_project, folder, symlinks=True)
    before = fingerprint(folder)
    assert main(["export", str(folder), "--format", "dlc-csv", "-o", str(tmp_path / "labels.csv")]) == 0
    assert main(["convert", str(folder), "-o", str(tmp_path / "motion.bvh")]) == 0
    assert fingerprint(folder) == before


@pytest.mark.parametrize("lock", ["", '{"pid": "x"}', "[" * 100_000, "fifo", "link"])
def test_convert_leaves_an_unreadable_lock_as_it_is_and_never_blocks_on_it(valid_project: Path, tmp_path: Path,
                                                                           capsys, lock: str) -> None:
    folder = tmp_path / "horse.mocap"
    shutil.copytree(valid_project, folder, symlinks=True)
    if lock == "fifo":
        os.mkfifo(folder / LOCK_FILE)
    elif lock == "link":
        (tmp_path / "elsewhere").write_text('{"pid": 1, "host": "h", "command": "c", "since": "s"}')
        (folder / LOCK_FILE).symlink_to(tmp_path / "elsewhere")
    else:
        (folder / LOCK_FILE).write_text(lock)
    before = fingerprint(folder, tmp_path / "elsewhere") if lock == "link" else fingerprint(folder)
    previous = signal.signal(signal.SIGALRM, _alarm)
    signal.alarm(HANG_SECONDS)
    try:
        code = main(["convert", str(folder), "-o", str(tmp_path / "motion.bvh")])
    finally:
        signal.alarm(0)
        signal.signal(signal.SIGALRM, previous)
    err = capsys.readouterr().err
    if lock in ("fifo", "link"):  # not a lock file at all: the folder is refused, the lock's path named
        assert code == 1 and err.startswith(f"{folder / LOCK_FILE}: error: "), err
    else:
        assert code == 0, err
    assert (fingerprint(folder, tmp_path / "elsewhere") if lock == "link" else fingerprint(folder)) == before


def test_a_whole_file_error_has_no_made_up_position(tmp_path: Path) -> None:
    with pytest.raises(ProjectError) as caught:
        load_project(tmp_path)
    assert str(caught.value) == f"{tmp_path / PROJECT_FILE}: error: no project.json here: not a tui-mocap project folder"
    assert caught.value.line is None and caught.value.column is None


def test_headers_are_read_before_any_array_is_allocated(valid_project: Path, tmp_path: Path) -> None:
    """The 4.3 GiB claim is refused from its header: nothing near that size is allocated."""
    import tracemalloc

    folder = tmp_path / "horse.mocap"
    shutil.copytree(valid_project, folder, symlinks=True)
    _huge_header(folder, tmp_path)
    tracemalloc.start()
    with pytest.raises(ProjectError):
        load_project(folder)
    peak = tracemalloc.get_traced_memory()[1]
    tracemalloc.stop()
    assert peak < 64 * 2**20
    assert ArrayHeader((10_000_000, 29, 2), np.dtype("<f8")).describe() == "float64 shaped (10000000, 29, 2)"


def _history_with(folder: Path, change: Callable[[dict, dict[str, np.ndarray]], None]) -> None:
    arrays = _arrays(folder / "history.npz")
    header = json.loads(str(arrays["header"]))
    change(header, arrays)
    arrays["header"] = np.array(json.dumps(header))
    buffer = io.BytesIO()
    np.savez(buffer, **arrays)
    (folder / "history.npz").write_bytes(buffer.getvalue())


def _first_patch(header: dict) -> tuple[int, int]:
    number = next(n for n, edit in enumerate(header["edits"]) if edit["patches"])
    return number, 0


def _index_past_the_rows(header: dict, arrays: dict[str, np.ndarray]) -> None:
    number, p = _first_patch(header)
    header["edits"][number]["patches"][p]["index"] = [10**15, 0]


def _a_point_of_1e300(header: dict, arrays: dict[str, np.ndarray]) -> None:
    number = next(n for n, edit in enumerate(header["edits"])
                  if any(patch["field"] == "points" for patch in edit["patches"]))
    p = next(p for p, patch in enumerate(header["edits"][number]["patches"]) if patch["field"] == "points")
    arrays[f"e{number}.p{p}.before"] = np.full_like(arrays[f"e{number}.p{p}.before"], 1e300)


def _a_wrong_shape(header: dict, arrays: dict[str, np.ndarray]) -> None:
    number, p = _first_patch(header)
    header["edits"][number]["patches"][p]["index"] = [["slice", None, None, None]]
    arrays[f"e{number}.p{p}.before"] = np.zeros((7, 3, 5))


@pytest.mark.parametrize("change", [_index_past_the_rows, _a_point_of_1e300, _a_wrong_shape])
def test_a_stored_history_that_would_not_replay_starts_a_fresh_one(tmp_path: Path, change) -> None:
    folder, _ = horse_project(tmp_path, count=3)
    session = MarkupSession.open(folder)
    session.place(30.0, 40.0)
    session.place(50.0, 40.0)  # building: a second joint
    session.select_frame(1)
    session.place(20.0, 30.0)
    session.project.close()
    kept = MarkupSession.open(folder)
    assert kept.history.can_undo  # the history as written replays
    kept.project.close()
    _history_with(folder, change)
    again = MarkupSession.open(folder)
    assert not again.history.can_undo and not again.history.can_redo
    assert again.markup.present[0].tolist() == [True, True]  # the mark-up itself is untouched
    again.project.close()


def test_a_long_string_under_the_cap_is_read(valid_project: Path, tmp_path: Path) -> None:
    """12 MiB of one string: the nesting scan once took 0.7 s a megabyte on it (past 40 s on
    50 MB), now a pass over the text (its time is bench/fuzz_projects.py's to measure)."""
    folder = tmp_path / "horse.mocap"
    shutil.copytree(valid_project, folder, symlinks=True)
    data = json.loads((folder / PROJECT_FILE).read_text())
    data["notes"] = "x" * (12 * 2**20)  # a key of a newer version: kept, and read
    (folder / PROJECT_FILE).write_text(json.dumps(data))
    project = load_project(folder)  # returns at all: the old scan ran for minutes on this
    assert len(project.extra["notes"]) == 12 * 2**20


def test_a_frame_outside_the_source_is_never_added(tmp_path: Path) -> None:
    """What the loader refuses is never written: grabbing past the source's last frame
    leaves the project as it was (and it still opens)."""
    folder, _ = horse_project(tmp_path)
    project = load_project(folder)
    before = [frame.index for frame in project.frames]
    image = np.zeros((project.height, project.width, 3), np.uint8)
    for index in (-1, project.source.frame_count, 10**18):
        with pytest.raises(ValueError, match="outside the source"):
            project.add(index, image)
    project.save()
    assert [frame.index for frame in load_project(folder).frames] == before
    assert sorted(path.name for path in (folder / "frames").iterdir()) == [f"frame_{i:06d}.png" for i in before]


@pytest.mark.parametrize("name", [LOCK_FILE, "history.npz", MARKUP_FILE, PROJECT_FILE])
def test_a_file_the_tool_rewrites_may_not_be_a_link_even_inside_the_folder(tmp_path: Path, name: str) -> None:
    """Writing the lock or the history through a link to markup.npz would overwrite the
    user's points: such a project is refused, and nothing in it changes."""
    folder, _ = horse_project(tmp_path)
    session = MarkupSession.open(folder)
    place_everywhere(session)
    session.flush()
    session.project.close()
    target = "project.json" if name == MARKUP_FILE else MARKUP_FILE
    if os.path.lexists(folder / name):
        os.replace(folder / name, tmp_path / "kept")
    os.symlink(target, folder / name)
    before = {path.name: path.read_bytes() for path in folder.iterdir() if path.is_file() and not path.is_symlink()}
    with pytest.raises(ProjectError, match="is a link"):
        MarkupSession.open(folder)
    assert main(["export", str(folder), "--format", "dlc-csv", "-o", str(tmp_path / "x.csv")]) == 1
    assert {path.name: path.read_bytes() for path in folder.iterdir() if path.is_file() and not path.is_symlink()} == before
