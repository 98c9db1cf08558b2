"""The mark-up screen's key table: every key, the Footer's order, and the mouse's rows of ``?``."""

from __future__ import annotations

from dataclasses import replace

from textual.binding import Binding

from ...annotation.sides import SIDE_KEY
from ..names import SIDE_PANEL_BINDINGS
from ..picture_budget import BANDWIDTH_HELP
from ..vcr import VCR_BINDINGS_BESIDE_A_CURSOR

OVERLAY_KEY = "f"  # the reconstruction over the footage (overlay_view.py)

# The arrows move the placing cursor here, so frames step with , and . (< and > by ten).
_FOOTER_STEPS = {"vcr_step(-1)": "Prev", "vcr_step(1)": "Next"}
_VCR_SHOWN = [replace(b, show=True, description=_FOOTER_STEPS[b.action]) for b in VCR_BINDINGS_BESIDE_A_CURSOR
              if b.action in _FOOTER_STEPS]
_VCR_QUIET = [replace(b, show=False) for b in VCR_BINDINGS_BESIDE_A_CURSOR if b.action not in _FOOTER_STEPS]

# Every key is a priority binding, as on the capture screen: a priority binding acts as soon as
# its key arrives while the others wait in the screen's queue, so `j` then `right` `enter`
# arriving in one read (over SSH, key repeat) would otherwise move and place the joint
# selected before `j`.
MARKUP_BINDINGS: list[Binding] = [replace(b, priority=True) for b in [
    # Shown in the Footer, most needed first: it shows as many as read in full at its width.
    Binding("enter", "place", "Place", tooltip="Place the selected joint (or, building, a new one) at the cursor"),
    Binding("j", "joint(1)", "Joint", tooltip="Select the next joint"),
    *_VCR_SHOWN,
    Binding("z", "zoom(1)", "Zoom", tooltip="Zoom in around the cursor (up to 8x)"),
    Binding("u,ctrl+z", "undo", "Undo", key_display="u", tooltip="Undo the last edit"),
    Binding("question_mark", "keys", "Keys", key_display="?", tooltip="Show every key of this screen"),
    Binding("q", "quit_markup", "Quit", tooltip="Quit (everything is already saved)"),
    Binding("v", "visibility", "Visible", tooltip="Visibility of the joint here: visible, occluded, absent"),
    Binding("t", "track", "Track", tooltip="Track: fill every frame from the points you placed"),
    Binding("d", "depth_sign", "Depth", tooltip="Flip the depth sign of the selected bone (towards / away from the camera)"),
    Binding("w", "write_bvh", "BVH", tooltip="Write the BVH file (3D reconstruction of every frame)"),
    Binding("L", "learn", "Learn", key_display="L",
            tooltip="Learn from the points you placed and pre-label the other frames (L again stops it)"),
    # Not in the Footer; all are in ? and the command palette.
    Binding(SIDE_KEY, "cycle_side", "Side", key_display=SIDE_KEY, show=False,
            tooltip="Side of the selected joint (and the joints below it): left, right, none -- left and right for the depth"),
    Binding("N", "next_to_label", "Label next", key_display="N", show=False,
            tooltip="Label next: go to the next frame the learner was least sure of"),
    Binding("ctrl+l", "learn('patches')", "Learn quickly", key_display="^l", show=False,
            tooltip="Learn quickly with the patch learner (seconds, no PyTorch), whichever learner L uses (^l again stops it)"),
    *_VCR_QUIET,
    *SIDE_PANEL_BINDINGS,
    Binding("left", "cursor(-1, 0)", "Cursor left", show=False),
    Binding("right", "cursor(1, 0)", "Cursor right", show=False),
    Binding("up", "cursor(0, -1)", "Cursor up", show=False),
    Binding("down", "cursor(0, 1)", "Cursor down", show=False),
    Binding("shift+left", "cursor(-10, 0)", "Cursor left 10", show=False),
    Binding("shift+right", "cursor(10, 0)", "Cursor right 10", show=False),
    Binding("shift+up", "cursor(0, -10)", "Cursor up 10", show=False),
    Binding("shift+down", "cursor(0, 10)", "Cursor down 10", show=False),
    Binding("ctrl+left", "pan(-8, 0)", "Pan left", show=False),
    Binding("ctrl+right", "pan(8, 0)", "Pan right", show=False),
    Binding("ctrl+up", "pan(0, -8)", "Pan up", show=False),
    Binding("ctrl+down", "pan(0, 8)", "Pan down", show=False),
    Binding("Z", "zoom(-1)", "Zoom out", key_display="Z", show=False),
    Binding("J", "joint(-1)", "Previous joint", key_display="J", show=False),
    Binding("b", "build", "Build", show=False, tooltip="Build the skeleton: placing adds a joint (on / off)"),
    Binding("e", "end_site", "End Site", show=False, tooltip="End Site: the last joint ends a chain; pick the next parent"),
    Binding("k", "keyframe", "Keyframe", show=False, tooltip="Mark this frame as a keyframe (on / off)"),
    Binding("A", "accept", "Accept", key_display="A", show=False,
            tooltip="Accept this frame's tracking suggestions (dim points): the reconstruction uses them from now on"),
    Binding("n", "rename", "Rename", show=False, tooltip="Rename the selected joint"),
    Binding("D", "typed_depth", "Type depth", show=False,
            tooltip="Type the selected bone's depth on this frame (length units, + towards the camera)"),
    Binding("p", "reparent", "Reparent", show=False, tooltip="Give the selected joint another parent"),
    Binding("i", "insert", "Insert", show=False, tooltip="Insert a joint between the selected joint and its parent"),
    Binding("x,delete", "delete", "Delete", key_display="x", show=False, tooltip="Delete the selected joint"),
    Binding("T", "template", "Template", key_display="T", show=False, tooltip="Use a skeleton template (horse, dog, biped, yours)"),
    Binding("C", "camera_setting", "Camera motion", key_display="C", show=False,
            tooltip="Take the hand-held camera's motion out before reconstruction: automatic, on, off"),
    Binding("S", "save_template", "Save template", key_display="S", show=False, tooltip="Save this skeleton as a template"),
    Binding("ctrl+y,U", "redo", "Redo", key_display="^y", show=False, tooltip="Redo what was undone"),
    Binding("escape", "back", "Back", show=False, tooltip="Back to the capture screen"),
    # The palette finds a command by its tooltip: each names its action in the words a user
    # would type for it (orbit, top view, check depth).
    Binding("c", "next_unsure", "Check depth", show=False,
            tooltip="Check depth: the next bone whose depth sign is uncertain (3D check), frame by frame like a spell checker"),
    Binding("o", "orbit_check(30)", "Orbit 3D", show=False, tooltip="Orbit the 3D check's view"),
    Binding("O", "top_check", "Top / 3/4", key_display="O", show=False, tooltip="3D check from the top view or three-quarter view"),
    Binding("R", "reconstruction_settings", "Settings", key_display="R", show=False,
            tooltip="Reconstruction settings: scale, side-on frame, smoothing, camera and field of view"),
    Binding(OVERLAY_KEY, "overlay_view", "Overlay", show=False,
            tooltip="Overlay: the 3D reconstruction projected back over the footage, each joint coloured by its error"),
]]

HELP_EXTRA = [
    ("click", "place the prompted joint there (building: add a joint); never moves a joint you placed: "
              "with all placed, the cursor goes there and enter moves it"),
    ("click marker", "select that joint (a click on the marker's own cell; one cell beside it places)"),
    ("drag marker", "move that joint (one undo step)"),
    ("wheel", "zoom around the mouse"),
    ("click timeline", "go to that frame"),
    ("click tree", "select that joint"),
    BANDWIDTH_HELP,
]
