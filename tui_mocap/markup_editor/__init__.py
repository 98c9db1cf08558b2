"""The mark-up editor's core, free of Textual: what the mark-up screen shows and does.

``session`` opens a project's mark-up, edits it through the undo history and saves it;
what the editor does lives by topic: ``shown_frame`` (the frame as drawn, the prompt, the
tree and inspector), ``skeleton_building`` (placing, adding and changing joints, templates),
``point_edits`` (a point's or a frame's edits), ``tracking_edits`` (tracking as edits, the
suggestion carried onto the next frame); ``viewport`` maps between source pixels and
displayed pixels; ``overlay`` paints a frame with its skeleton as half-block cells;
``timeline`` says what each frame's state is.
"""
