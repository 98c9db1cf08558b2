import json

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp
from conftest import corpus_file

import tui_mocap
from tui_mocap.annotation.markup import PointSource, Visibility, empty_markup
from tui_mocap.reconstruction.settings import ReconstructionSettings
from tui_mocap.project import GrabbedFrame, new_project, read_project_markup
from tui_mocap.video.source import SourceInfo
from tui_mocap.annotation.skeleton_json import write_skeleton
from tui_mocap.cli import main
from tui_mocap.formats.dlc_csv import format_dlc_csv, parse_dlc_csv, read_dlc_csv
from tui_mocap.kinematics import positions
from tui_mocap.reconstruction.from_points import world_to_image
from tui_mocap.synthetic import HORSE_END_NAMES, orthographic_view, trotting_horse

HAND_LABELS_3_INDEX = """scorer,,,anna,anna,anna,anna
bodyparts,,,nose,nose,tail,tail
coords,,,x,y,x,y
labeled-data,clip,img000.png,10.5,20,30,40
labeled-data,clip,img001.png,,,31,41
"""

ANALYSIS = """scorer,DLC_resnet50,DLC_resnet50,DLC_resnet50,DLC_resnet50,DLC_resnet50,DLC_resnet50
bodyparts,nose,nose,nose,tail,tail,tail
coords,x,y,likelihood,x,y,likelihood
0,10,20,0.99,30,40,0.95
1,11,21,0.5,31,41,0.91
"""


def horse_project(tmp_path, frames=12):
    view = orthographic_view(trotting_horse(frames=frames, turn_degrees=60), 2.0, end_names=HORSE_END_NAMES, length_unit=100.0)
    markup = empty_markup(view.definition, frames)
    markup.points[:] = view.points
    markup.visibility[:] = Visibility.VISIBLE
    markup.source[:] = PointSource.USER
    markup.depth_signs[:] = view.signs
    markup.points[5, 3] = np.nan
    markup.visibility[5, 3] = Visibility.ABSENT
    project = new_project(tmp_path / "trot.mocap", SourceInfo(tmp_path / "clip", "images", 640, 480, frames, 30.0))
    for n in range(frames):  # frames listed without their images: export and convert read only the mark-up
        project.record(GrabbedFrame(n, n / 30))
    project.store_markup(markup)
    project.settings = ReconstructionSettings(scale=view.pixels_per_unit)
    project.save()
    return project.folder, view


def test_three_index_columns_and_empty_cells():
    labels = parse_dlc_csv(HAND_LABELS_3_INDEX)
    assert labels.index == ["labeled-data/clip/img000.png", "labeled-data/clip/img001.png"]
    assert labels.likelihood is None and labels.scorer == "anna"
    assert np.isnan(labels.points[1, 0]).all() and labels.points[1, 1].tolist() == [31.0, 41.0]


def test_analysis_layout_drops_points_below_the_likelihood_threshold():
    labels = parse_dlc_csv(ANALYSIS)
    assert np.isnan(labels.points[1, 0]).all() and labels.points[1, 1].tolist() == [31.0, 41.0]
    assert parse_dlc_csv(ANALYSIS, likelihood_threshold=0.4).points[1, 0].tolist() == [11.0, 21.0]


def test_real_hand_label_file():
    labels = read_dlc_csv(corpus_file("video/dlc_openfield_labeled_m4s1/CollectedData_Pranav.csv"))
    assert labels.bodyparts == ["snout", "leftear", "rightear", "tailbase"]
    assert labels.points.shape == (116, 4, 2) and labels.index[0] == "labeled-data/m4s1/img0000.png"
    assert labels.points[0, 0].tolist() == [21.521, 265.428]


@pytest.mark.parametrize("text, where, message", [
    ("bodyparts,a,a\ncoords,x,y\n0,1,2\n", "1:1", "expected the header row 'scorer'"),
    ("scorer,s,s\ncoords,x,y\n0,1,2\n", "2:1", "expected the header row 'bodyparts'"),
    ("scorer,s,s\nbodyparts,a,a\ncoords,x,y\n0,1,2\n1,1,2x\n", "5:5", "expected a number (a y), found '2x'"),
    ("scorer,s,s,s\nbodyparts,a,a,a\ncoords,x,y,z\n", "3:12", "expected x, y or likelihood"),
])
def test_errors_name_line_and_column(text, where, message):
    with pytest.raises(tui_mocap.MotionFileError) as caught:
        parse_dlc_csv(text, "l.csv")
    assert str(caught.value).startswith(f"l.csv:{where}: error: ") and message in str(caught.value)


def test_format_then_parse_round_trips():
    points = np.array([[[1.25, 2.5], [np.nan, np.nan]], [[3.0, 4.0], [5.0, 6.0]]])
    text = format_dlc_csv(["a", "b"], points, np.ones((2, 2)), ["f0", "f1"])
    assert text.splitlines()[3] == "f0,1.25,2.5,1,,,"
    assert np.array_equal(parse_dlc_csv(text).points, points, equal_nan=True)


def test_export_writes_deeplabcut_layout(tmp_path, capsys):
    folder, view = horse_project(tmp_path)
    out = tmp_path / "labels.csv"
    assert main(["export", str(folder), "--format", "dlc-csv", "-o", str(out)]) == 0
    lines = out.read_text().splitlines()
    assert [line.split(",")[0] for line in lines[:3]] == ["scorer", "bodyparts", "coords"]
    assert lines[2].split(",")[1:4] == ["x", "y", "likelihood"]
    assert lines[3].startswith("frames/frame_000000.png,")
    labels = read_dlc_csv(out)
    assert labels.bodyparts == view.definition.names
    assert np.isnan(labels.points[5, 3]).all()
    keep = ~np.isnan(labels.points)
    assert np.abs(labels.points[keep] - view.points[keep]).max() < 1e-3


def test_convert_labels_with_a_skeleton_reprojects_onto_them(tmp_path, capsys):
    folder, view = horse_project(tmp_path)
    labels, skeleton, bvh = tmp_path / "labels.csv", tmp_path / "SKELETON.json", tmp_path / "out.bvh"
    main(["export", str(folder), "--format", "dlc-csv", "-o", str(labels)])
    text = labels.read_text().splitlines()
    text[1] += ",extra_part,extra_part,extra_part"
    text[0] += ",tui-mocap,tui-mocap,tui-mocap"
    text[2] += ",x,y,likelihood"
    text[3:] = [line + ",1,2,1" for line in text[3:]]
    labels.write_text("\n".join(text) + "\n")
    write_skeleton(view.definition, skeleton)
    assert main(["convert", str(labels), "--skeleton", str(skeleton), "-o", str(bvh)]) == 0
    err = capsys.readouterr().err
    assert "extra_part" in err and "filled by interpolation" in err
    motion = tui_mocap.load(bvh)
    assert motion.frame_count == 12
    names = motion.skeleton.point_names
    assert "left_fore_knee" in names and "left_fore_fetlock_End" in names


@pytest.mark.parametrize("refine", ["--no-refine", "--refine"])
def test_convert_project_folder_to_bvh(tmp_path, refine):
    folder, view = horse_project(tmp_path)
    bvh = tmp_path / "out.bvh"
    assert main(["convert", str(folder), "-o", str(bvh), refine]) == 0
    project = read_project_markup(folder)
    assert project.markup.frame_count == 12
    from tui_mocap.workflows import reconstruct_markup

    result = reconstruct_markup(project.markup, project.project.settings.with_overrides(refine=refine == "--refine"))
    motion = tui_mocap.load(bvh)
    all_names = motion.skeleton.point_names
    points = positions(motion)[:, [all_names.index(n) for n in result.point_names]]
    reprojected = world_to_image(points, result.origin)
    error = np.abs(reprojected - view.points).max(axis=(1, 2))
    # The project stores points to 1/1000 px; frame 5 lacks the neck, whose interpolated
    # guess bends the withers' rigid fit a little. Unrefined, every bone is drawn at its
    # length, so the BVH lands on the marks; the refinement trades up to about two pixels
    # at the hooves for one length per bone over the clip, taken from the marks (within 1%
    # of the truth on these twelve frames).
    exact = refine == "--no-refine"
    assert np.delete(error, 5).max() < (0.01 if exact else 2.5) and error[5] < 3.0


def test_convert_real_hand_labels(tmp_path, capsys):
    csv_path = corpus_file("video/dlc_openfield_labeled_m4s1/CollectedData_Pranav.csv")
    skeleton = tmp_path / "mouse.json"
    skeleton.write_text(json.dumps({"joints": [
        {"name": "tailbase", "parent": None}, {"name": "snout", "parent": "tailbase"},
        {"name": "leftear", "parent": "snout"}, {"name": "rightear", "parent": "snout"}]}))
    out = tmp_path / "mouse.bvh"
    assert main(["convert", str(csv_path), "--skeleton", str(skeleton), "-o", str(out)]) == 0
    assert tui_mocap.load(out).frame_count == 116


def test_convert_errors_are_located_and_exit_codes_right(tmp_path, capsys):
    labels = tmp_path / "l.csv"
    labels.write_text(HAND_LABELS_3_INDEX)
    skeleton = tmp_path / "S.json"
    skeleton.write_text(json.dumps({"joints": [{"name": "nose", "parent": None}, {"name": "ear", "parent": "nose"}]}))
    assert main(["convert", str(labels), "-o", str(tmp_path / "o.bvh")]) == 2
    assert "--skeleton" in capsys.readouterr().err
    assert main(["convert", str(labels), "--skeleton", str(skeleton), "-o", str(tmp_path / "o.bvh")]) == 1
    err = capsys.readouterr().err
    assert err.startswith(f"{labels}:2:1: error: skeleton joint 'ear' not among the body parts") and "Traceback" not in err
    labels.write_text(HAND_LABELS_3_INDEX.replace("30,40", "30,forty"))
    skeleton.write_text(json.dumps({"joints": [{"name": "nose", "parent": None}, {"name": "tail", "parent": "nose"}]}))
    assert main(["convert", str(labels), "--skeleton", str(skeleton), "-o", str(tmp_path / "o.bvh")]) == 1
    assert capsys.readouterr().err.startswith(f"{labels}:4:41: error: expected a number (tail y), found 'forty'")
    assert main(["export", str(tmp_path), "--format", "dlc-csv", "-o", str(tmp_path / "x.csv")]) == 1
    assert "project.json" in capsys.readouterr().err


def test_skeleton_option_is_checked_against_the_input(tmp_path, capsys):
    labels = tmp_path / "l.csv"
    labels.write_text(ANALYSIS)
    asf = tmp_path / "walk.asf"
    asf.write_text(":version 1.10\n")
    assert main(["convert", str(labels), "--skeleton", str(asf), "-o", str(tmp_path / "o.bvh")]) == 1
    assert "takes a SKELETON.json skeleton" in capsys.readouterr().err
    bvh = tmp_path / "a.bvh"
    tui_mocap.save(trotting_horse(frames=2), bvh)
    # A skeleton file for an input that has its own is a usage error.
    assert main(["convert", str(bvh), "--skeleton", str(tmp_path / "S.json"), "-o", str(tmp_path / "b.bvh")]) == 2
    assert "--skeleton applies only to .amc, .csv files" in capsys.readouterr().err


def test_likelihood_threshold_option(tmp_path, capsys):
    labels = tmp_path / "l.csv"
    labels.write_text(ANALYSIS)
    skeleton = tmp_path / "S.json"
    skeleton.write_text(json.dumps({"joints": [{"name": "tail", "parent": None}, {"name": "nose", "parent": "tail"}]}))
    out = tmp_path / "o.bvh"
    assert main(["convert", str(labels), "--skeleton", str(skeleton), "-o", str(out)]) == 0
    # The last frame's nose has no marked frame after it: held, and said so, not "interpolated".
    err = capsys.readouterr().err
    assert "1 points absent before the first or after the last frame marked, held from the nearest one " \
           "(not interpolated), on 1 point-frames: nose (1 frame)" in err
    assert "filled by interpolation" not in err
    assert main(["convert", str(labels), "--skeleton", str(skeleton), "--likelihood-threshold", "0.4", "-o", str(out)]) == 0
    assert "filled" not in capsys.readouterr().err
    assert main(["convert", str(labels), "--skeleton", str(skeleton), "--fps", "0", "-o", str(out)]) == 2
    assert "--fps must be positive" in capsys.readouterr().err


def test_frame_reader_reads_the_projects_frames(tmp_path):
    import cv2

    from tui_mocap.project import frame_reader

    folder, _ = horse_project(tmp_path, frames=8)
    (folder / "frames").mkdir(exist_ok=True)
    cv2.imwrite(str(folder / "frames" / "frame_000001.png"), np.full((4, 6, 3), 7, np.uint8))
    read = frame_reader(folder, read_project_markup(folder).frame_names)
    assert read(1).shape == (4, 6, 3) and read(1)[0, 0, 0] == 7
    with pytest.raises(tui_mocap.MotionFileError, match="cannot read this frame image"):
        read(2)


@settings(max_examples=50, deadline=None)
@given(hnp.arrays(np.float64, st.tuples(st.integers(1, 6), st.integers(1, 4), st.just(2)),
                  elements=st.one_of(st.floats(-5000, 5000), st.just(np.nan))),
       st.lists(st.sampled_from(["nose", "ear, left", 'tail "base"', "paw"]), min_size=4, max_size=4, unique=True))
def test_any_labels_survive_writing_and_reading(points, names):
    points[np.isnan(points).any(axis=-1)] = np.nan
    bodyparts = names[: points.shape[1]]
    text = format_dlc_csv(bodyparts, points, np.ones(points.shape[:2]), [f"img{n}.png" for n in range(points.shape[0])])
    labels = parse_dlc_csv(text)
    assert labels.bodyparts == bodyparts
    assert np.allclose(labels.points, points, atol=5e-5, equal_nan=True)


def test_reconstruction_options_for_labels(tmp_path, capsys):
    labels = tmp_path / "l.csv"
    labels.write_text(ANALYSIS)
    skeleton = tmp_path / "S.json"
    skeleton.write_text(json.dumps({"joints": [{"name": "tail", "parent": None}, {"name": "nose", "parent": "tail", "length": 1}]}))
    out = tmp_path / "o.bvh"
    base = ["convert", str(labels), "--skeleton", str(skeleton), "-o", str(out), "--likelihood-threshold", "0"]
    assert main(base + ["--scale", "40"]) == 0
    offset = tui_mocap.load(out).skeleton.end_sites[0].offset
    assert np.linalg.norm(offset) == pytest.approx(40.0)  # the bone is 28.3 px long in the image: the rest is depth
    assert main(base + ["--side-on-frame", "1", "--smoothing", "3"]) == 0
    assert main(base + ["--side-on-frame", "9"]) == 1
    assert "side-on frame 9 is not among the 2 frames" in capsys.readouterr().err
    assert main(base + ["--scale", "-1"]) == 2
