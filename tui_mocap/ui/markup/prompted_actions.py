"""The mark-up screen's actions that ask first (a name, a parent, a template, a depth) in a
dialog, then call the session with the answer."""

from __future__ import annotations

from collections.abc import Callable

from textual.app import App

from ...markup_editor.session import MarkupSession
from ...markup_editor.skeleton_building import suggest_name
from .prompts import ChoicePrompt, NamePrompt


class PromptedActions:
    """For the mark-up screen: it provides the session, ``_attempt`` (run a session call,
    tell what went wrong), ``_say`` (tell what was done) and ``redraw``."""

    session: MarkupSession
    app: App
    _attempt: Callable[..., object]
    _say: Callable[[object], None]
    redraw: Callable[[], None]
    notify: Callable[..., None]

    def action_end_site(self) -> None:
        choices = self._attempt(self.session.end_site)
        if choices:
            self.app.push_screen(ChoicePrompt(f"{self.session.joint_name} is an End Site. The next joint hangs from:", choices),
                                 self._parent_chosen)

    def _parent_chosen(self, name: str | None) -> None:
        if name is None:
            self.session.cancel_parent_choice()
            self.redraw()
            return
        self._attempt(lambda: self.session.choose_parent(name))

    def action_typed_depth(self) -> None:
        session = self.session
        current = session.typed_depth()
        question = (f"Depth of {session.joint_name} from its parent on {session.frame_label()}, in bone-length units, "
                    "+ towards the camera (empty: from the reconstruction):")
        self.app.push_screen(NamePrompt(question, "" if current is None else f"{current:g}"),
                             lambda text: text is not None and self._say(self._attempt(lambda: session.set_typed_depth(text))))

    def action_rename(self) -> None:
        self.app.push_screen(NamePrompt(f"Rename {self.session.joint_name} to:", self.session.joint_name),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.rename(name))))

    def action_reparent(self) -> None:
        choices = self.session.parent_choices()
        if self.session.skeleton.joints[self.session.joint].parent is None or not choices:
            self.notify("the root has no parent; reparent its children instead", severity="warning")
            return
        self.app.push_screen(ChoicePrompt(f"New parent of {self.session.joint_name}:", choices,
                                          self.session.skeleton.joints[self.session.joint].parent),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.reparent(name))))

    def action_insert(self) -> None:
        suggestion = suggest_name(self.session.skeleton, self.session.joint_name)
        self.app.push_screen(NamePrompt(f"Name of the joint to insert above {self.session.joint_name}:", suggestion),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.insert_joint(name))))

    def action_template(self) -> None:
        self.app.push_screen(ChoicePrompt("Skeleton template (joints with the same names keep their points):",
                                          self.session.template_choices()),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.apply_template(name))))

    def action_save_template(self) -> None:
        suggestion = self.session.skeleton.name or self.session.project.folder.stem
        self.app.push_screen(NamePrompt("Save this skeleton as the template:", suggestion), self._template_named)

    def _template_named(self, name: str | None) -> None:
        if name is None:
            return
        path = self._attempt(lambda: self.session.save_template(name), redraw=False)
        if path is not None:
            self.notify(f"saved template {path}", timeout=4)
