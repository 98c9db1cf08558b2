"""Small pieces of English the command line and the player share."""

from __future__ import annotations


def counted(count: int, noun: str) -> str:
    """``1 frame``, ``2 frames``, ``1 End Site``.

    >>> counted(1, "frame"), counted(0, "joint"), counted(6, "End Site")
    ('1 frame', '0 joints', '6 End Sites')
    """
    return f"{count} {noun}{'' if count == 1 else 's'}"


SUGGESTIONS_WARN_ABOVE = 0.2  # above this share of suggestions left out, writing a BVH says so


def suggestions_left_out(share: float) -> str | None:
    """What writing a BVH says when many points were tracking suggestions, left out of
    the reconstruction until the user accepts them (None when few were).

    >>> suggestions_left_out(0.37)
    '37% of the points are tracking suggestions not yet accepted: they were left out; press A on a frame of the mark-up to accept its suggestions'
    >>> suggestions_left_out(0.1) is None
    True
    """
    if share <= SUGGESTIONS_WARN_ABOVE:
        return None
    return (f"{share:.0%} of the points are tracking suggestions not yet accepted: they were left out; "
            "press A on a frame of the mark-up to accept its suggestions")
