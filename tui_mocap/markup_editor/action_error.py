"""The one error of the mark-up editor's actions: a message the user can act on."""

from __future__ import annotations


class MarkupActionError(Exception):
    """An action the user asked for cannot be done; the message says why and what to do.

    >>> MarkupActionError("nothing to undo").message
    'nothing to undo'
    """

    def __init__(self, message: str) -> None:
        super().__init__(message)
        self.message = message
