"""Whole datasets: folders in validate and convert, the process pool, Dask, records, summary."""

from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np
import pytest

from conftest import CORPUS
from tui_mocap import load, positions, save
from tui_mocap.cli import main
from tui_mocap.datasets import FileRecord, FileTask, find_motion_files, plan_outputs, run_tasks
from tui_mocap.datasets.runner import in_task_order, run_task
from tui_mocap.motion_files import motion_extensions
from tui_mocap.progress import ProgressBar
from tui_mocap.synthetic import trotting_horse

EXTENSIONS = motion_extensions(standalone=True)


@pytest.fixture
def dataset(tmp_path) -> Path:
    """takes/ with BVH at two depths, a CMU-style subject (01.asf + two takes), a lone ASF,
    a file of another kind and a hidden folder."""
    root = tmp_path / "takes"
    (root / "horse" / "trot").mkdir(parents=True)
    (root / "cmu" / "01").mkdir(parents=True)
    (root / ".cache").mkdir()
    save(trotting_horse(frames=6), root / "horse" / "short.bvh")
    save(trotting_horse(frames=9), root / "horse" / "trot" / "long.BVH")
    save(trotting_horse(frames=4), root / "cmu" / "01" / "01.amc")  # writes 01.asf beside it
    (root / "cmu" / "01" / "01.amc").rename(root / "cmu" / "01" / "01_01.amc")
    save(trotting_horse(frames=5), root / "cmu" / "01" / "01_02.amc")
    (root / "cmu" / "01" / "01_02.asf").unlink()  # both takes read the subject's 01.asf
    save(trotting_horse(frames=1), root / "cmu" / "legs.asf")
    (root / "horse" / "notes.txt").write_text("not motion")
    save(trotting_horse(frames=2), root / ".cache" / "stale.bvh")
    return root


def run(capsys, *args: str) -> tuple[int, str, str]:
    code = main([str(a) for a in args])
    out, err = capsys.readouterr()
    return code, out, err


def records(out: str) -> list[dict]:
    return [json.loads(line) for line in out.splitlines()]


# ---------------------------------------------------------------- discovery

def test_folders_are_searched_recursively_by_extension(dataset) -> None:
    found = [str(t.relative) for t in find_motion_files([dataset], EXTENSIONS)]
    # sorted per folder; .txt and the hidden folder left out; 01.asf is part of the takes that read it
    assert found == ["cmu/legs.asf", "cmu/01/01_01.amc", "cmu/01/01_02.amc", "horse/short.bvh", "horse/trot/long.BVH"]


def test_a_skeleton_named_on_the_command_line_is_kept_and_duplicates_are_read_once(dataset) -> None:
    subject = dataset / "cmu" / "01"
    found = find_motion_files([subject / "01.asf", subject, subject / "01_01.amc"], EXTENSIONS)
    assert [t.source.name for t in found] == ["01.asf", "01_01.amc", "01_02.amc"]


def test_an_empty_folder_is_a_problem_not_a_silent_nothing(tmp_path) -> None:
    (tmp_path / "empty").mkdir()
    (found,) = find_motion_files([tmp_path / "empty"], EXTENSIONS)
    assert found.problem.startswith("is a folder with no motion files in it (looked for .amc, .asf")
    assert run_task(lambda task: None, found).status == "error"


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no fifos on this system")
def test_a_fifo_or_dangling_link_in_a_folder_is_reported_not_opened(capsys, dataset) -> None:
    os.mkfifo(dataset / "horse" / "pipe.bvh")  # opening it to read would block the run forever
    (dataset / "horse" / "gone.bvh").symlink_to(dataset / "nowhere.bvh")
    code, out, _ = run(capsys, "validate", dataset / "horse", "--json")
    found = {Path(r["path"]).name: r for r in records(out)}
    assert code == 1 and found["short.bvh"]["status"] == "ok"
    assert found["pipe.bvh"]["message"].endswith("pipe.bvh: error: is not a regular file (a fifo, device or socket), not read")
    assert found["gone.bvh"]["message"].endswith("gone.bvh: error: is a symbolic link to nothing")


def test_outputs_keep_the_layout_and_refuse_two_inputs_for_one_file(tmp_path) -> None:
    tasks = [FileTask(Path("a/x/walk.bvh"), Path("x/walk.bvh")), FileTask(Path("b/walk.bvh"), Path("walk.bvh")),
             FileTask(Path("c/walk.htr"), Path("walk.htr"))]
    planned = plan_outputs(tasks, tmp_path / "out", ".amc")
    assert planned[0].target == tmp_path / "out" / "x" / "walk.amc" and planned[0].problem is None
    assert planned[1].problem == f"{tmp_path / 'out' / 'walk.amc'} is also the output of c/walk.htr"
    assert "also the output of b/walk.bvh" in planned[2].problem


def test_an_output_that_is_its_own_input_is_refused(dataset) -> None:
    (task,) = plan_outputs(find_motion_files([dataset / "horse" / "short.bvh"], EXTENSIONS), dataset / "horse", ".bvh")
    assert task.problem == f"would be replaced by its own output {dataset / 'horse' / 'short.bvh'}"


# ---------------------------------------------------------------- validate

def test_validate_a_folder_with_a_bad_file_goes_on_and_exits_1(capsys, dataset) -> None:
    bad = dataset / "horse" / "broken.bvh"
    bad.write_text((dataset / "horse" / "short.bvh").read_text().replace("CHANNELS 3", "CHANNELS 4", 1))
    code, out, err = run(capsys, "validate", dataset, "--json")
    assert code == 1
    by_name = {Path(r["path"]).name: r for r in records(out)}
    assert len(by_name) == 6 and sum(r["status"] == "ok" for r in by_name.values()) == 5
    broken = by_name["broken.bvh"]
    assert broken["status"] == "error" and broken["message"].startswith(f"{bad}:") and ": error: " in broken["message"]
    assert broken["frames"] is None and broken["joints"] is None
    assert by_name["long.BVH"] | {"seconds": 0} == {"path": str(dataset / "horse" / "trot" / "long.BVH"), "status": "ok",
                                                     "message": "", "frames": 9, "joints": 23, "seconds": 0, "output": None}
    assert by_name["01_02.amc"]["frames"] == 5 and all(r["seconds"] >= 0 for r in by_name.values())
    assert "error        1" in err and "6 files in" in err


def test_validate_prints_lines_in_input_order_then_a_summary_table(capsys, dataset) -> None:
    code, out, err = run(capsys, "validate", dataset / "horse", dataset / "cmu")
    assert code == 0
    lines = out.splitlines()
    assert [line.split()[1].rstrip(":") for line in lines] == [
        str(dataset / p) for p in ("horse/short.bvh", "horse/trot/long.BVH", "cmu/legs.asf", "cmu/01/01_01.amc", "cmu/01/01_02.amc")]
    assert lines[1] == f"ok       {dataset / 'horse' / 'trot' / 'long.BVH'}: 9 frames, 23 joints"
    table = err.splitlines()
    assert table[0].split() == ["status", "files", "frames", "seconds"]
    assert table[1].split()[:3] == ["ok", "5", str(6 + 9 + 1 + 4 + 5)]
    assert table[4].split()[:2] == ["all", "5"] and table[5].startswith("5 files in ")


def test_one_and_two_jobs_give_the_same_records(capsys, dataset) -> None:
    (dataset / "cmu" / "bad.amc").write_text("not an amc\n")
    outcomes = []
    for jobs in ("1", "2"):
        code, out, _ = run(capsys, "validate", dataset, "--json", "--jobs", jobs)
        outcomes.append((code, [r | {"seconds": None} for r in records(out)]))
    assert outcomes[0] == outcomes[1] and outcomes[0][0] == 1


def test_validate_of_one_file_prints_no_table(capsys, dataset) -> None:
    code, out, err = run(capsys, "validate", dataset / "horse" / "short.bvh")
    assert code == 0 and out == f"ok       {dataset / 'horse' / 'short.bvh'}: 6 frames, 23 joints\n" and err == ""


def test_the_skeleton_option_in_a_folder_run_is_for_the_amc_files(capsys, dataset) -> None:
    skeleton = dataset / "cmu" / "01" / "01.asf"
    code, out, _ = run(capsys, "convert", dataset, "-o", dataset.parent / "out", "--skeleton", skeleton, "--json")
    assert code == 0 and {r["status"] for r in records(out)} == {"ok"}


@pytest.mark.skipif(not (CORPUS / "asfamc").exists(), reason="the shared corpus (../shared/corpus) is not beside the repository")
def test_validate_the_corpus_folders(capsys) -> None:
    code, out, _ = run(capsys, "validate", CORPUS / "asfamc", CORPUS / "bvh", "--json")
    found = records(out)
    assert code == 0 and len(found) > 20
    assert {"01_01.amc", "walk_01.amc", "priman.amc"} <= {Path(r["path"]).name for r in found}
    assert "01.asf" not in {Path(r["path"]).name for r in found}  # read as the takes' skeleton


# ---------------------------------------------------------------- convert

def test_convert_keeps_the_layout_under_the_output_folder(capsys, dataset, tmp_path) -> None:
    out = tmp_path / "bvh"
    code, stdout, err = run(capsys, "convert", dataset, "-o", out)
    assert code == 0, err
    written = sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file())
    assert written == ["cmu/01/01_01.bvh", "cmu/01/01_02.bvh", "cmu/legs.bvh", "horse/short.bvh", "horse/trot/long.bvh"]
    for source in ("cmu/01/01_02.amc", "horse/trot/long.BVH"):
        original, copy = load(dataset / source), load(out / Path(source).with_suffix(".bvh"))
        assert np.abs(positions(copy) - positions(original)).max() < 1e-3
    assert f"ok       {dataset / 'horse' / 'short.bvh'} -> {out / 'horse' / 'short.bvh'}: 6 frames, 23 joints" in stdout
    assert "5 files in" in err


def test_convert_to_amc_writes_each_skeleton_beside_its_take(capsys, dataset, tmp_path) -> None:
    out = tmp_path / "acclaim"
    assert run(capsys, "convert", dataset / "horse", "-o", out, "--format", "amc")[0] == 0
    assert sorted(str(p.relative_to(out)) for p in out.rglob("*") if p.is_file()) == [
        "short.amc", "short.asf", "trot/long.amc", "trot/long.asf"]
    assert load(out / "trot" / "long.amc").frame_count == 9


def test_one_file_with_format_goes_into_the_folder(capsys, dataset, tmp_path) -> None:
    out = tmp_path / "out"
    code, stdout, _ = run(capsys, "convert", dataset / "horse" / "short.bvh", "-o", out, "--format", "asf")
    assert code == 0 and (out / "short.asf").is_file() and stdout.startswith("ok ")


def test_convert_goes_on_past_bad_files_and_reports_them(capsys, dataset, tmp_path) -> None:
    (dataset / "horse" / "zero.bvh").write_text("HIERARCHY\nROOT a\n{\n OFFSET 0 0 zero\n}\n")
    (dataset / "horse" / "zero.htr").write_text("")  # also wants out/horse/zero.bvh
    out = tmp_path / "out"
    code, stdout, _ = run(capsys, "convert", dataset, "-o", out, "--json", "--jobs", "2")
    assert code == 1
    found = {str(Path(r["path"]).relative_to(dataset)): r for r in records(stdout)}
    assert found["horse/zero.bvh"]["status"] == "error"
    assert found["horse/zero.bvh"]["message"] == f"{dataset / 'horse' / 'zero.bvh'}: error: {out / 'horse' / 'zero.bvh'} is also the output of {dataset / 'horse' / 'zero.htr'}"
    assert found["horse/trot/long.BVH"] == found["horse/trot/long.BVH"] | {"status": "ok", "output": str(out / "horse" / "trot" / "long.bvh")}
    assert (out / "horse" / "trot" / "long.bvh").is_file() and not (out / "horse" / "zero.bvh").exists()


def test_an_output_folder_inside_the_input_is_not_read_again(capsys, dataset) -> None:
    out = dataset / "converted"
    assert run(capsys, "convert", dataset / "horse", dataset / "cmu", "-o", out)[0] == 0
    code, stdout, _ = run(capsys, "convert", dataset, "-o", out, "--json")
    assert code == 0 and not any("converted" in r["path"] for r in records(stdout))


def test_single_file_convert_is_unchanged(capsys, dataset, tmp_path) -> None:
    target = tmp_path / "walk.bvh"
    code, out, err = run(capsys, "convert", dataset / "cmu" / "01" / "01_01.amc", "-o", target)
    assert (code, out, err) == (0, "", "") and load(target).frame_count == 4


@pytest.mark.parametrize("output, says", [
    ("file.bvh", "writes into a folder, not a file"),  # an existing file
    ("new.bvh", "looks like a file"),
    ("-", "writes into a folder, not a file"),
])
def test_a_file_as_the_output_of_a_folder_is_a_usage_error(capsys, dataset, tmp_path, output, says) -> None:
    (tmp_path / "file.bvh").write_text("")
    target = output if output == "-" else tmp_path / output
    code, stdout, err = run(capsys, "convert", dataset, "-o", target)
    assert code == 2 and says in err and stdout == ""
    assert not (tmp_path / "new.bvh").exists()


@pytest.mark.parametrize("option", [["--jobs", "0"], ["--jobs", "two"], ["--format", "htr"]])
def test_nonsense_dataset_options_are_usage_errors(capsys, dataset, tmp_path, option) -> None:
    with pytest.raises(SystemExit) as caught:
        main(["convert", str(dataset), "-o", str(tmp_path / "out"), *option])
    assert caught.value.code == 2 and not (tmp_path / "out").exists()


def test_convert_json_of_one_file_is_one_record(capsys, dataset, tmp_path) -> None:
    code, out, _ = run(capsys, "convert", dataset / "horse" / "short.bvh", "-o", tmp_path / "a.amc", "--json")
    (record,) = records(out)
    assert code == 0 and record["status"] == "ok" and record["output"] == str(tmp_path / "a.amc")


# ---------------------------------------------------------------- the runner

def refuse_named_bad(task: FileTask):
    """A job for the runner tests: dies outright on ``die.bvh``, raises a bug on ``bug.bvh``."""
    if task.source.name == "die.bvh":
        os._exit(3)  # what the out-of-memory killer does to a worker
    if task.source.name == "bug.bvh":
        raise KeyError("a bug of ours")
    return load(task.source)


def test_a_bug_in_a_job_is_an_error_record_naming_the_file(dataset) -> None:
    record = run_task(refuse_named_bad, FileTask(dataset / "bug.bvh", Path("bug.bvh")))
    assert record.status == "error"
    assert record.message == f"{dataset / 'bug.bvh'}: error: internal error: KeyError: 'a bug of ours'"


def test_a_worker_that_dies_costs_only_its_own_file(dataset) -> None:
    good = find_motion_files([dataset / "horse"], EXTENSIONS)
    tasks = good[:1] + [FileTask(dataset / "die.bvh", Path("die.bvh"))] + good[1:]
    found = list(in_task_order(run_tasks(tasks, refuse_named_bad, jobs=2), lambda done: None))
    assert [r.status for r in found] == ["ok", "error", "ok"]
    assert "the process reading it stopped" in found[1].message


def test_the_progress_bar_steps_aside_for_a_line() -> None:
    import io

    stream = io.StringIO()
    bar = ProgressBar(stream)
    bar(1, 4, "files")
    bar.clear()
    bar(2, 4, "files")  # redrawn at once, although within the 0.1 s between redraws
    assert stream.getvalue() == "\r" + "[#######.......................]  1/4 files" + "\r\x1b[K" + "\r[###############...............]  2/4 files"


def test_records_are_plain_data() -> None:
    import pickle

    record = FileRecord("a.bvh", "warning", "1 line ignored", 3, 2, 0.5, "out/a.bvh")
    assert pickle.loads(pickle.dumps(record)) == record


def test_a_dask_cluster_runs_the_same_files(capsys, dataset) -> None:
    distributed = pytest.importorskip("distributed", reason="Dask distributed is not installed (pip install 'tui-mocap[dask]')")
    (dataset / "cmu" / "bad.amc").write_text("not an amc\n")
    code, local, _ = run(capsys, "validate", dataset, "--json", "--jobs", "1")
    with distributed.LocalCluster(n_workers=1, threads_per_worker=2, processes=True, dashboard_address=None) as cluster:
        code_dask, remote, err = run(capsys, "validate", dataset, "--json", "--scheduler", cluster.scheduler_address)
        out = dataset.parent / "out"
        code_convert, converted, _ = run(capsys, "convert", dataset / "horse", "-o", out, "--json",
                                         "--scheduler", cluster.scheduler_address)
    assert code == code_dask == 1
    assert code_convert == 0 and [r["output"] for r in records(converted)] == [str(out / "short.bvh"), str(out / "trot" / "long.bvh")]
    assert load(out / "trot" / "long.bvh").frame_count == 9
    assert [r | {"seconds": 0} for r in records(remote)] == [r | {"seconds": 0} for r in records(local)]
    assert f"Dask at {cluster.scheduler_address}" in err


def test_an_unreachable_scheduler_is_a_usage_error(capsys, dataset, monkeypatch) -> None:
    pytest.importorskip("distributed", reason="Dask distributed is not installed (pip install 'tui-mocap[dask]')")
    import distributed

    def refuse(address, timeout):
        raise OSError(f"Timed out trying to connect to {address}")

    monkeypatch.setattr(distributed, "Client", refuse)
    code, _, err = run(capsys, "validate", dataset, "--scheduler", "tcp://127.0.0.1:9")
    assert code == 2 and "cannot reach the Dask scheduler at tcp://127.0.0.1:9" in err
