"""The mark-up screen's actions that ask first (a name, a parent, a template, a depth) in a
dialog, then call the session with the answer."""

from __future__ import annotations

from collections.abc import Callable

from textual.app import App

from ...errors import MotionFileError
from ...markup_editor.session import MarkupActionError, MarkupSession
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

    def _refused_before_asking(self) -> bool:
        """A project open read-only changes nothing: say so before a dialog asks for what
        would then be refused."""
        if self.session.read_only:
            self.notify("this project is open read-only (another session holds it): nothing can change",
                        severity="warning")
        return self.session.read_only

    def _in_dialog(self, action: Callable[[str], object]) -> Callable[[str], str | None]:
        """A session call run on a dialog's text: what it refuses is said in the dialog,
        which stays open with the focus, so no key meant for it reaches the screen."""
        def act(text: str) -> str | None:
            try:
                said = action(text)
            except MarkupActionError as error:
                return error.message
            except MotionFileError as error:
                return str(error)
            self._say(said)
            self.redraw()
            return None
        return act

    def action_typed_depth(self) -> None:
        if self._refused_before_asking():
            return
        session = self.session
        if session.skeleton.joints[session.joint].parent is None:
            self.notify("the root has no bone: select a joint with a parent to type its depth", severity="warning")
            return
        current = session.typed_depth()
        question = (f"Depth of {session.joint_name} from its parent on {session.frame_label()}, in bone-length units, "
                    "+ towards the camera (empty: from the reconstruction):")
        self.app.push_screen(NamePrompt(question, "" if current is None else f"{current:g}",
                                        self._in_dialog(session.set_typed_depth)))

    def action_rename(self) -> None:
        if self._refused_before_asking():
            return
        self.app.push_screen(NamePrompt(f"Rename {self.session.joint_name} to:", self.session.joint_name,
                                        self._in_dialog(self.session.rename)))

    def action_reparent(self) -> None:
        if self._refused_before_asking():
            return
        choices = self.session.parent_choices()
        if self.session.skeleton.joints[self.session.joint].parent is None or not choices:
            self.notify("the root has no parent; reparent its children instead", severity="warning")
            return
        self.app.push_screen(ChoicePrompt(f"New parent of {self.session.joint_name}:", choices,
                                          self.session.skeleton.joints[self.session.joint].parent),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.reparent(name))))

    def action_insert(self) -> None:
        if self._refused_before_asking():
            return
        suggestion = suggest_name(self.session.skeleton, self.session.joint_name)
        self.app.push_screen(NamePrompt(f"Name of the joint to insert above {self.session.joint_name}:", suggestion,
                                        self._in_dialog(self.session.insert_joint)))

    def action_template(self) -> None:
        if self._refused_before_asking():
            return
        self.app.push_screen(ChoicePrompt("Skeleton template (joints with the same names keep their points):",
                                          self.session.template_choices()),
                             lambda name: name is not None and self._say(self._attempt(lambda: self.session.apply_template(name))))

    def action_save_template(self) -> None:
        session = self.session
        suggestion = session.skeleton.name or session.project.folder.stem
        self.app.push_screen(NamePrompt("Save this skeleton as the template:", suggestion,
                                        self._in_dialog(lambda name: f"saved template {session.save_template(name)}"),
                                        session.template_exists))
