"""The mark-up editor's core: no UI imports, the viewport's geometry, the tracking plan."""

from __future__ import annotations


import numpy as np
import pytest

from tui_mocap.annotation.markup import empty_markup
from tui_mocap.annotation.skeleton_definition import JointSpec, SkeletonDefinition
from tui_mocap.markup_editor.tracking_plan import plan_tracking
from tui_mocap.markup_editor.viewport import ImageViewport


@pytest.mark.parametrize("zoom", [1.0, 2.0, 8.0])
def test_viewport_maps_there_and_back_and_zooms_about_the_point(zoom: float) -> None:
    view = ImageViewport(960, 540, 80, 20).zoomed(zoom, 300.0, 200.0)
    assert view.to_source(*view.to_display(123.25, 77.5)) == pytest.approx((123.25, 77.5))
    before = ImageViewport(960, 540, 80, 20).to_display(300.0, 200.0)
    if zoom > 1:
        assert view.to_display(300.0, 200.0) == pytest.approx(before)
    assert view.source_per_pixel == pytest.approx(1 / (view.fit_scale * zoom))


def test_viewport_cannot_be_panned_off_the_image() -> None:
    view = ImageViewport(100, 100, 50, 25).zoomed(4, 50.0, 50.0).panned(10_000, -10_000)
    assert view.centre == (100.0, 0.0)
    assert ImageViewport(100, 100, 50, 25).panned(30, 30).centre == (50.0, 50.0)  # at 1x the whole image shows


def test_tracking_plan_uses_each_joints_own_placed_frames() -> None:
    markup = empty_markup(SkeletonDefinition((JointSpec("a"), JointSpec("b", "a"))), 8)
    for frame, joint in ((0, 0), (5, 0), (2, 1)):
        markup.points[frame, joint] = (frame, joint)
        markup.visibility[frame, joint] = 1
        markup.source[frame, joint] = 1
    spans = {(s.start, s.stop, s.joints, s.between) for s in plan_tracking(markup).spans}
    assert spans == {(0, 5, (0,), True), (5, 8, (0,), False), (2, -1, (1,), False), (2, 8, (1,), False)}
    covered = plan_tracking(markup).points_from
    assert covered[:, 0].all() and covered[:, 1].all()
    assert np.isnan(plan_tracking(markup).points[1]).all()  # only the user's points start tracks
