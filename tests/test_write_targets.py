"""Writers never replace a file the user did not name, and write a pair all or nothing.

``convert X -o 01.amc`` also writes ``01.asf``: the skeleton every other take of subject 01
reads. A device, a folder or the input itself is never an output.
"""

from __future__ import annotations

import errno
import os
import stat

import numpy as np
import pytest

from conftest import corpus_file
from tui_mocap import load, positions, save
from tui_mocap.atomic import NotAFileError, atomic_write_bytes, atomic_write_files
from tui_mocap.cli import main
from tui_mocap.errors import AmcError
from tui_mocap.formats.acclaim import acclaim_names
from tui_mocap.synthetic import trotting_horse


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main(list(args))
    out, err = capsys.readouterr()
    return code, out, err


@pytest.fixture
def horse_file(tmp_path):
    path = tmp_path / "horse.bvh"
    save(trotting_horse(frames=6), path)
    return path


@pytest.fixture
def subject(tmp_path):
    """A read-only ``01.asf`` as CMU ships it, serving other takes."""
    asf = tmp_path / "01.asf"
    asf.write_bytes(corpus_file("asfamc/cmu/01.asf").read_bytes())
    asf.chmod(0o444)
    return asf


def test_amc_beside_a_differing_asf_is_refused(capsys, horse_file, subject) -> None:
    before = subject.read_bytes()
    code, _, err = run(capsys, "convert", str(horse_file), "-o", str(subject.with_suffix(".amc")))
    assert code == 1
    assert err.startswith(f"{subject}: error: exists and differs from the skeleton of 01.amc; not replaced")
    assert "--force" in err and "--skeleton-out" in err
    assert subject.read_bytes() == before and stat.S_IMODE(subject.stat().st_mode) == 0o444
    assert sorted(p.name for p in subject.parent.iterdir()) == ["01.asf", "horse.bvh"]


def test_force_replaces_the_asf(capsys, horse_file, subject) -> None:
    amc = subject.with_suffix(".amc")
    code, _, _ = run(capsys, "convert", str(horse_file), "-o", str(amc), "--force")
    assert code == 0
    back, source = load(amc), load(horse_file)
    index = [back.skeleton.names.index(name) for name in acclaim_names(source.skeleton)]
    joints = len(source.skeleton.joints)
    assert np.abs(positions(back)[:, index] - positions(source)[:, :joints]).max() < 1e-5 * source.skeleton.size()


def test_skeleton_out_leaves_the_asf_beside_alone(capsys, horse_file, subject, tmp_path) -> None:
    before = subject.read_bytes()
    amc, rig = tmp_path / "01.amc", tmp_path / "horse_rig.asf"
    code, _, err = run(capsys, "convert", str(horse_file), "-o", str(amc), "--skeleton-out", str(rig))
    assert code == 0
    assert subject.read_bytes() == before and rig.exists()
    assert f"note: {amc} reads with --skeleton {rig}" in err
    back = load(amc, skeleton=rig)
    assert back.frame_count == 6


def test_skeleton_out_is_for_amc_outputs(capsys, horse_file, tmp_path) -> None:
    code, _, err = run(capsys, "convert", str(horse_file), "-o", str(tmp_path / "o.bvh"), "--skeleton-out", str(tmp_path / "s.asf"))
    assert code == 2 and "--skeleton-out" in err


def test_the_same_asf_is_left_as_it_is(horse_file, tmp_path) -> None:
    motion = load(horse_file)
    save(motion, tmp_path / "take.amc")
    asf = tmp_path / "take.asf"
    asf.chmod(0o444)
    stamp = asf.stat().st_mtime_ns
    inode = asf.stat().st_ino
    motion.values = motion.values[:3]
    save(motion, tmp_path / "take.amc")  # a shorter take, the same skeleton
    assert asf.stat().st_ino == inode and asf.stat().st_mtime_ns == stamp
    assert load(tmp_path / "take.amc").frame_count == 3


def test_a_full_disk_on_the_second_file_replaces_neither(horse_file, tmp_path, monkeypatch) -> None:
    motion = load(horse_file)
    save(motion, tmp_path / "pair.amc")
    asf, amc = (tmp_path / "pair.asf").read_bytes(), (tmp_path / "pair.amc").read_bytes()
    import tui_mocap.atomic as atomic

    staged = atomic._staged
    calls = []

    def second_fails(path, data):
        calls.append(path)
        if len(calls) == 2:
            raise OSError(errno.ENOSPC, "No space left on device", str(path))
        return staged(path, data)

    monkeypatch.setattr(atomic, "_staged", second_fails)
    other = trotting_horse(frames=4, stride_frames=10.0)
    other.skeleton.joints[1].offset = other.skeleton.joints[1].offset * 2  # a different skeleton: the .asf changes too
    with pytest.raises(OSError):
        save(other, tmp_path / "pair.amc", force=True)
    assert [p.name for p in calls] == ["pair.asf", "pair.amc"]
    assert (tmp_path / "pair.asf").read_bytes() == asf and (tmp_path / "pair.amc").read_bytes() == amc
    assert sorted(p.name for p in tmp_path.iterdir()) == ["horse.bvh", "pair.amc", "pair.asf"]
    calls.clear()
    assert main(["convert", str(horse_file), "-o", str(tmp_path / "new.amc")]) == 1  # a new pair: neither appears
    assert sorted(p.name for p in tmp_path.iterdir()) == ["horse.bvh", "pair.amc", "pair.asf"]


def test_a_failed_second_rename_puts_the_first_file_back(tmp_path, monkeypatch) -> None:
    first, second = tmp_path / "a.asf", tmp_path / "a.amc"
    first.write_bytes(b"old skeleton")
    import tui_mocap.atomic as atomic

    real = atomic.replace_with_usual_mode

    def fail_second(temp, path):
        if path.name == "a.amc":
            raise OSError(errno.EIO, "Input/output error", str(path))
        real(temp, path)

    monkeypatch.setattr(atomic, "replace_with_usual_mode", fail_second)
    with pytest.raises(OSError):
        atomic_write_files([(first, b"new skeleton"), (second, b"new frames")])
    assert first.read_bytes() == b"old skeleton" and not second.exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.asf"]


def test_dev_null_is_refused_and_stays_a_device(capsys, horse_file) -> None:
    code, _, err = run(capsys, "convert", str(horse_file), "-o", "/dev/null")
    assert code == 1
    assert err.strip() == "/dev/null: error: is a device, not a file to write; -o - writes to standard output"
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode)
    # The core refuses it too, for every writer: as root a rename would replace the node.
    with pytest.raises(NotAFileError):
        atomic_write_bytes("/dev/null", b"x")
    with pytest.raises(AmcError, match="is a device"):
        save(load(horse_file), horse_file.with_suffix(".amc"), skeleton_out="/dev/null")
    assert stat.S_ISCHR(os.stat("/dev/null").st_mode) and not horse_file.with_suffix(".amc").exists()


def test_a_fifo_is_refused_without_blocking(capsys, horse_file, tmp_path) -> None:
    fifo = tmp_path / "out.bvh"
    os.mkfifo(fifo)
    code, _, err = run(capsys, "convert", str(horse_file), "-o", str(fifo))
    assert code == 1 and err.strip() == f"{fifo}: error: is a fifo, not a file to write"
    assert stat.S_ISFIFO(os.stat(fifo).st_mode)


@pytest.mark.parametrize("command", [["convert"], ["positions"]])
def test_the_input_itself_is_refused(capsys, horse_file, tmp_path, command) -> None:
    before = horse_file.read_bytes()
    link = tmp_path / "link.bvh"
    link.symlink_to(horse_file)
    for output, named in ((horse_file, ""), (link, f" ({horse_file})")):
        code, _, err = run(capsys, *command, str(horse_file), "-o", str(output))
        assert code == 2
        assert err.strip() == (f"tui-mocap {command[0]}: error: -o {output} is an input of this command{named}; "
                               "write to another name")
    assert horse_file.read_bytes() == before


def test_the_skeleton_of_an_amc_input_is_an_input(capsys, subject, tmp_path) -> None:
    (tmp_path / "01_01.amc").symlink_to(corpus_file("asfamc/cmu/01_01.amc"))
    code, _, err = run(capsys, "convert", str(tmp_path / "01_01.amc"), "-o", str(subject))
    assert code == 2 and f"-o {subject} is an input of this command" in err


def test_dash_writes_bvh_to_standard_output(capsys, tmp_path) -> None:
    source = tmp_path / "two.bvh"
    save(load(corpus_file("asfamc/cmu/01_01.amc")), source, channels="exact")
    code, out, _ = run(capsys, "convert", str(source), "-o", "-")
    assert code == 0 and out.startswith("HIERARCHY\n") and "CHANNELS 2" not in out
    code, exact, _ = run(capsys, "convert", str(source), "-o", "-", "--channels", "exact")
    assert code == 0 and exact == source.read_text()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["two.bvh"]


def test_writing_through_a_symbolic_link_keeps_the_link(tmp_path) -> None:
    real = tmp_path / "takes" / "walk.bvh"
    real.parent.mkdir()
    real.write_text("old")
    link = tmp_path / "walk.bvh"
    link.symlink_to(real)
    save(trotting_horse(frames=2), link)
    assert link.is_symlink() and load(real).frame_count == 2
