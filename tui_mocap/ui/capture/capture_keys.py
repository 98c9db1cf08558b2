"""The capture screen's key table, and which keys belong to one view only."""

from __future__ import annotations

from dataclasses import replace

from textual.binding import Binding

from ..vcr import VCR_BINDINGS

# Every key is a priority binding, like the VCR keys: a priority binding acts as soon as its
# key arrives while the others wait in the screen's queue, so `c` then `right` arriving in one
# read (over SSH, key repeat) would otherwise step first and grab the next frame.
# The Footer shows the keys with show=True; at 80 columns every one of them reads in full.
CAPTURE_BINDINGS: list[Binding] = [replace(b, priority=True) for b in [
    *VCR_BINDINGS,
    Binding("i", "mark_in", "In", tooltip="Mark in: the range starts at this frame"),
    Binding("o", "mark_out", "Out", tooltip="Mark out: the range ends at this frame"),
    Binding("c", "grab", "Grab", tooltip="Grab this frame"),
    Binding("enter", "grab_range", "Range", tooltip="Grab frames of the in..out range..."),
    Binding("v", "toggle_view", "View", tooltip="Switch between the source and the saved frames"),
    Binding("x", "remove", "Remove", tooltip="Remove this frame from the saved frames"),
    Binding("X", "remove_all", "Remove all", show=False, tooltip="Remove all saved frames..."),
    Binding("u", "undo_remove", "Undo", tooltip="Undo the last removal"),
    Binding("escape", "stop_grab", "Stop grab", show=False, tooltip="Stop the running grab"),
    Binding("ctrl+s", "save", "Save", show=False, tooltip="Save the project now (it autosaves too)"),
    Binding("S", "steady", "Steady", show=False, tooltip="Steady picture: take the camera's own motion out (on / off)"),
    Binding("question_mark", "keys", "Keys", tooltip="Show every key of this screen"),
    Binding("q", "quit_capture", "Quit", tooltip="Quit (the project is saved)"),
]]
SOURCE_ONLY = {"mark_in", "mark_out", "grab", "grab_range"}
SAVED_ONLY = {"remove", "remove_all", "undo_remove"}
