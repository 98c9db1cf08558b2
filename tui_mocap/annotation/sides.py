"""Left and right of a skeleton: written on its joints, read from their names, or found as
pairs of limbs by the tree's shape.

A joint's ``side`` in SKELETON.json holds for everything below it. Where no side is
written, the name fills it in for the spellings people use -- ``left_hip``, ``LeftUpLeg``,
``Bip01_L_Thigh``, ``l_hip``, ``hip_l``, ``hip.L``, ``lhip``, ``Lleg``, ``near_fore``
(a horse's near side is its left), ``FL_paw`` / ``HR_paw`` / ``LF`` / ``RH``
(quadrupeds) -- but only when the name's mirror image (``r_hip`` for ``l_hip``) is a joint
of the same skeleton, so ``leg``, ``Lower``, ``RootJoint`` or ``head`` are not read as
sided. Sibling limbs of the same shape and similar lengths under one joint are a pair even
without sides (``hip_a`` / ``hip_b``): the depth priors that need only the pair (the
body's midplane) use it; those that need which one is the left (a knee's facing) do not,
and :func:`sides_note` says how to tell them.
"""

from __future__ import annotations

import re
from collections.abc import Collection, Sequence
from dataclasses import dataclass, replace

import numpy as np

from ..skeleton import children_of
from .skeleton_definition import SIDES, SkeletonDefinition
from .skeleton_edits import _descends_from

LEFT, RIGHT = SIDES
SIDE_KEY = "F"  # (flank) the mark-up key that cycles the selected joint's side (ui/markup/markup_keys.py)
LENGTH_RATIO = 0.5  # each bone of one limb at least half its mirror bone's length ...
TOTAL_RATIO = 0.8  # ... and the limb at least 80% of its mirror's total length
MAX_ALIKE = 6  # more sibling limbs of one shape than this are not looked at for pairs
CLEARLY_WORSE = 2.0  # of three limbs of one shape, a pair is the one twice as alike as any other pairing

# Whole words (a token of the name) that say a side, and what the mirror side says.
_WORD_SIDE = {"left": LEFT, "right": RIGHT, "l": LEFT, "r": RIGHT, "near": LEFT, "off": RIGHT,
              "fl": LEFT, "hl": LEFT, "lf": LEFT, "lh": LEFT, "fr": RIGHT, "hr": RIGHT, "rf": RIGHT, "rh": RIGHT}
_MIRROR_WORD = {"left": "right", "l": "r", "near": "off", "fl": "fr", "hl": "hr", "lf": "rf", "lh": "rh"}
_MIRROR_WORD.update({b: a for a, b in list(_MIRROR_WORD.items())})
_GLUED = ("left", "right", "near", "off", "l", "r")  # written straight before a part name: lhip, Lleg, leftfoot
# Tokens: a capital run before a capitalised word (the L of LHip), capitalised or lower
# words, capital runs, digits; anything else separates (_ . - : space).
_TOKEN = re.compile(r"[A-Z]+(?=[A-Z][a-z])|[A-Z]?[a-z]+|[A-Z]+|[0-9]+")


def _same_case(word: str, like: str) -> str:
    """``word`` written in the case of ``like``: ``Right`` for ``Left``, ``R`` for ``L``."""
    if like.isupper():
        return word.upper()
    return word[:1].upper() + word[1:] if like[:1].isupper() else word


def side_spellings(name: str) -> list[tuple[str, int, int, str]]:
    """(side, start, end, mirror text) for every place in ``name`` that could say a side,
    the whole words first, then side words glued to a part name: ``name[start:end]``
    spells the side, the mirror text spells the other. ``Leg`` could be ``L`` + ``eg``:
    only a joint named ``Reg`` would make it one (:func:`name_side`).

    >>> side_spellings("Bip01_L_Thigh"), side_spellings("Lleg"), side_spellings("LeftUpLeg")
    ([('left', 6, 7, 'R')], [('left', 0, 1, 'R')], [('left', 0, 4, 'Right'), ('left', 6, 7, 'R')])
    """
    found, glued = [], []
    for token in _TOKEN.finditer(name):
        word, start, end = token.group(), token.start(), token.end()
        lower = word.lower()
        if lower in _WORD_SIDE:
            found.append((_WORD_SIDE[lower], start, end, _same_case(_MIRROR_WORD[lower], word)))
            continue
        for side_word in _GLUED:
            rest = word[len(side_word):]
            if lower.startswith(side_word) and len(rest) >= 2 and rest.isalpha():
                glued.append((_WORD_SIDE[side_word], start, start + len(side_word),
                              _same_case(_MIRROR_WORD[side_word], word[:len(side_word)])))
                break
    return found + glued


def name_side(name: str, names: Collection[str]) -> tuple[str, str] | None:
    """The side ``name`` spells and its mirror partner's name, when that partner is one of
    ``names`` (the skeleton's joints); None otherwise.

    >>> skeleton = ["hips", "l_hip", "r_hip", "hip_l", "hip_r", "lhip", "rhip", "Lleg", "Rleg", "near_fore", "off_fore",
    ...             "FL_paw", "FR_paw", "LeftUpLeg", "RightUpLeg", "leg", "Lower", "RootJoint", "head", "hip_a", "hip_b"]
    >>> [name_side(n, skeleton) for n in ("l_hip", "hip_r", "lhip", "Lleg", "near_fore", "FR_paw", "LeftUpLeg")]
    [('left', 'r_hip'), ('right', 'hip_l'), ('left', 'rhip'), ('left', 'Rleg'), ('left', 'off_fore'), ('right', 'FL_paw'), ('left', 'RightUpLeg')]
    >>> [name_side(n, skeleton) for n in ("leg", "Lower", "RootJoint", "head", "hip_a", "hips")]
    [None, None, None, None, None, None]
    """
    for side, start, end, mirror_text in side_spellings(name):
        mirror = name[:start] + mirror_text + name[end:]
        if mirror != name and mirror in names:
            return side, mirror
    return None


@dataclass(frozen=True)
class LimbPair:
    """The top joints of two mirror-image limbs (hips, shoulders)."""

    left: int  # the first of the two when the side is unknown
    right: int
    known: bool  # which one is the left is known
    source: str  # "written" (the side key), "names", "mirror" (the other of the pair has a side) or "shape"


@dataclass(frozen=True)
class BodySides:
    sides: tuple[str | None, ...]  # per joint "left", "right" or None (the middle, or unknown)
    sources: tuple[str | None, ...]  # per joint "written", "names", "mirror", "inherited" or None
    pairs: tuple[LimbPair, ...]  # the known pairs by their left joint's order, then the unknown ones

    @property
    def known_pairs(self) -> tuple[LimbPair, ...]:
        return tuple(pair for pair in self.pairs if pair.known)

    @property
    def unknown_pairs(self) -> tuple[LimbPair, ...]:
        return tuple(pair for pair in self.pairs if not pair.known)


def _shapes(children: list[list[int]]) -> list[int]:
    """Each joint's subtree shape as a number: equal numbers are trees of the same shape
    (0: a joint with no children). Worked out from the leaves up, without recursion."""
    numbers: dict[tuple[int, ...], int] = {(): 0}
    shapes = [0] * len(children)
    for joint in range(len(children) - 1, -1, -1):  # children come after their parents
        key = tuple(sorted(shapes[c] for c in children[joint]))
        shapes[joint] = numbers.setdefault(key, len(numbers))
    return shapes


def _subtree_totals(children: list[list[int]], lengths: np.ndarray) -> np.ndarray:
    totals = np.nan_to_num(np.asarray(lengths, np.float64)).copy()
    for joint in range(len(children) - 1, -1, -1):
        totals[joint] += sum(totals[c] for c in children[joint])
    return totals


def _limb_lengths(top: int, children: list[list[int]], shapes: list[int], totals: np.ndarray,
                  lengths: np.ndarray) -> list[float]:
    """The limb's bone lengths from ``top`` down, children in shape order (ties: longer first)."""
    found, stack = [], [top]
    while stack:
        joint = stack.pop()
        found.append(float(lengths[joint]))
        stack.extend(sorted(children[joint], key=lambda c: (shapes[c], -totals[c]), reverse=True))
    return found


def limb_mismatch(a: Sequence[float], b: Sequence[float]) -> float:
    """How far two limbs' bone lengths (in matching order) are from mirror images: the
    largest relative difference of a bone or of the whole; unknown (NaN) lengths agree with
    anything.

    >>> round(limb_mismatch([0.1, 0.43, 0.42], [0.11, 0.41, 0.44]), 3), round(limb_mismatch([0.1, 0.4], [0.1, 0.2]), 3)
    (0.091, 0.5)
    """
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    known = np.isfinite(a) & np.isfinite(b) & (a > 0) & (b > 0)
    if not known.any():
        return 0.0
    small, large = np.minimum(a[known], b[known]), np.maximum(a[known], b[known])
    return float(max(np.max(1 - small / large), 1 - small.sum() / large.sum()))


def similar_limbs(a: Sequence[float], b: Sequence[float]) -> bool:
    """Mirror images by their lengths: each bone at least :data:`LENGTH_RATIO` of its
    partner, the whole at least :data:`TOTAL_RATIO`.

    >>> similar_limbs([0.1, 0.43, 0.42], [0.11, 0.41, 0.44]), similar_limbs([0.1, 0.43, 0.42], [0.1, 0.2, 0.2])
    (True, False)
    """
    a, b = np.asarray(a, np.float64), np.asarray(b, np.float64)
    known = np.isfinite(a) & np.isfinite(b) & (a > 0) & (b > 0)
    if not known.any():
        return True
    small, large = np.minimum(a[known], b[known]), np.maximum(a[known], b[known])
    return bool(np.all(small >= LENGTH_RATIO * large) and small.sum() >= TOTAL_RATIO * large.sum())


def clear_pairs(limbs: Sequence[Sequence[float]]) -> list[tuple[int, int]]:
    """Which of several sibling limbs of one shape are mirror pairs, by their lengths: a
    pair is taken when its limbs are similar (:func:`similar_limbs`) and every other
    similar pairing of either limb is at least :data:`CLEARLY_WORSE` times as far off (a
    person's neck and head beside two arms of the same shape). Indices into ``limbs``.

    >>> clear_pairs([[0.1, 0.1], [0.3, 0.26], [0.31, 0.25]]), clear_pairs([[0.3, 0.3], [0.3, 0.3], [0.3, 0.3]])
    ([(1, 2)], [])
    """
    similar = [(limb_mismatch(limbs[i], limbs[j]), i, j) for i in range(len(limbs)) for j in range(i + 1, len(limbs))
               if similar_limbs(limbs[i], limbs[j])]
    taken = []
    for mismatch, i, j in similar:
        rivals = [other for other, a, b in similar if (a, b) != (i, j) and {a, b} & {i, j}]
        if all(other >= CLEARLY_WORSE * max(mismatch, 1e-3) for other in rivals):
            taken.append((i, j))
    return taken


def _joint_sides(names: Sequence[str], parents: np.ndarray, written: Sequence[str | None],
                 joint_of: Collection[str]) -> tuple[list, list, list]:
    """Per joint the side, where it came from, and whether it traces back to a written side."""
    sides: list[str | None] = [None] * len(names)
    sources: list[str | None] = [None] * len(names)
    strong = [False] * len(names)
    for joint, parent in enumerate(parents.tolist()):
        named = name_side(names[joint], joint_of)
        if written[joint] is not None:
            sides[joint], sources[joint], strong[joint] = written[joint], "written", True
        elif parent >= 0 and strong[parent]:
            sides[joint], sources[joint], strong[joint] = sides[parent], "inherited", True
        elif named is not None:
            sides[joint], sources[joint] = named[0], "names"
        elif parent >= 0 and sides[parent] is not None:
            sides[joint], sources[joint] = sides[parent], "inherited"
    return sides, sources, strong


def body_sides(names: Sequence[str], parents: np.ndarray, written: Sequence[str | None] | None = None,
               lengths: np.ndarray | None = None) -> BodySides:
    """Every joint's side and the body's pairs of limbs. ``written``: the sides written on
    the joints (:attr:`~.skeleton_definition.SkeletonDefinition.given_sides`); ``lengths``
    (bone lengths, NaN where unknown) keep a pair found by shape alone to limbs of similar
    lengths.

    >>> parents = np.array([-1, 0, 1, 0, 3, 0])
    >>> found = body_sides(["pelvis", "hip_a", "knee_a", "hip_b", "knee_b", "tail"], parents)
    >>> found.sides, found.pairs
    ((None, None, None, None, None, None), (LimbPair(left=1, right=3, known=False, source='shape'),))

    A side written on one of the pair gives the other the opposite:

    >>> body_sides(["pelvis", "hip_a", "knee_a", "hip_b", "knee_b", "tail"], parents, [None, None, None, "right", None, None]).sides
    (None, 'left', 'left', 'right', 'right', None)
    """
    parents = np.asarray(parents, np.int64)
    joints = len(names)
    joint_of = {name: joint for joint, name in enumerate(names)}
    written = [None] * joints if written is None else list(written)
    lengths = np.full(joints, np.nan) if lengths is None else np.asarray(lengths, np.float64)
    sides, sources, _ = _joint_sides(names, parents, written, joint_of)
    children = children_of(parents)
    shapes = _shapes(children)
    tops = [j for j in range(joints) if sides[j] is not None and (parents[j] < 0 or sides[parents[j]] is None)]
    known = _named_pairs(names, parents, sides, sources, shapes, tops, joint_of)
    paired = {joint for pair in known for joint in (pair.left, pair.right)}
    unknown: list[LimbPair] = []
    totals = _subtree_totals(children, lengths)
    covered = np.zeros(joints, bool)
    for joint in range(joints):
        if parents[joint] >= 0 and (covered[parents[joint]] or parents[joint] in paired):
            covered[joint] = True
        if covered[joint] or sides[joint] is not None:
            continue
        free = [c for c in children[joint] if shapes[c] and c not in paired and (sides[c] is None or c in tops)]
        for shape in dict.fromkeys(shapes[c] for c in free):
            alike = [c for c in free if shapes[c] == shape]
            if not 2 <= len(alike) <= MAX_ALIKE:  # more: fingers, a centipede's legs, no one pair stands out
                continue
            for first, second in clear_pairs([_limb_lengths(c, children, shapes, totals, lengths) for c in alike]):
                _pair_by_shape(alike[first], alike[second], children, sides, sources, known, unknown, paired)
    known.sort(key=lambda pair: pair.left)
    return BodySides(tuple(sides), tuple(sources), tuple(known) + tuple(unknown))


def _named_pairs(names: Sequence[str], parents: np.ndarray, sides: list, sources: list, shapes: list[int], tops: list[int],
                 joint_of: dict[str, int]) -> list[LimbPair]:
    """Pairs of sided limbs: each left top with the right top its name mirrors, or else
    the right top of the same shape under the same parent."""
    right_tops = {j for j in tops if sides[j] == RIGHT}
    paired: set[int] = set()
    pairs = []
    for left in (j for j in tops if sides[j] == LEFT):
        named = name_side(names[left], joint_of)
        partner = joint_of[named[1]] if named is not None else -1
        if partner not in right_tops or partner in paired:
            same = [j for j in tops if j in right_tops and j not in paired and parents[j] == parents[left]
                    and shapes[j] == shapes[left]]
            partner = same[0] if same else -1
        if partner >= 0:
            paired |= {left, partner}
            source = "written" if "written" in (sources[left], sources[partner]) else "names"
            pairs.append(LimbPair(left, partner, True, source))
    return pairs


def _pair_by_shape(a: int, b: int, children: list[list[int]], sides: list, sources: list, known: list[LimbPair],
                   unknown: list[LimbPair], paired: set[int]) -> None:
    """Two sibling limbs of one shape: a pair without a side, or, when one of them has a
    side, the other gets the opposite one."""
    if sides[a] is None and sides[b] is None:
        unknown.append(LimbPair(a, b, False, "shape"))
    elif sides[a] is None or sides[b] is None:
        sided, other = (a, b) if sides[b] is None else (b, a)
        _mirror_below(other, RIGHT if sides[sided] == LEFT else LEFT, children, sides, sources)
        left, right = (sided, other) if sides[sided] == LEFT else (other, sided)
        known.append(LimbPair(left, right, True, "mirror"))
    else:
        return
    paired |= {a, b}


def _mirror_below(top: int, side: str, children: list[list[int]], sides: list, sources: list) -> None:
    stack = [top]
    while stack:
        joint = stack.pop()
        if sides[joint] is None:
            sides[joint], sources[joint] = side, "mirror" if joint == top else "inherited"
            stack.extend(children[joint])


def mirror_joints(names: Sequence[str], parents: np.ndarray, found: BodySides) -> np.ndarray:
    """Per joint the joint mirroring it on the body's other side, -1 for none: names that
    mirror each other (:func:`name_side`), and down each pair of limbs (a known side or
    not) the joints at the same place in both, children matched in shape order (the
    skeleton's order among equals). Paired bones have equal lengths, left or right.

    >>> names, parents = ["pelvis", "hip_a", "knee_a", "hip_b", "knee_b", "tail"], np.array([-1, 0, 1, 0, 3, 0])
    >>> mirror_joints(names, parents, body_sides(names, parents)).tolist()
    [-1, 3, 4, 1, 2, -1]
    """
    parents = np.asarray(parents, np.int64)
    joint_of = {name: joint for joint, name in enumerate(names)}
    partner = np.full(len(names), -1, np.int64)
    for joint, name in enumerate(names):
        named = name_side(name, joint_of)
        if named is not None:
            partner[joint] = joint_of[named[1]]
    children = children_of(parents)
    shapes = _shapes(children)
    stack = [(pair.left, pair.right) for pair in found.pairs]
    while stack:
        a, b = stack.pop()
        if partner[a] < 0 and partner[b] < 0:
            partner[a], partner[b] = b, a
        below_a, below_b = (sorted(children[j], key=shapes.__getitem__) for j in (a, b))
        if [shapes[c] for c in below_a] == [shapes[c] for c in below_b]:
            stack.extend(zip(below_a, below_b))
    return partner


def definition_sides(definition: SkeletonDefinition, lengths: np.ndarray | None = None) -> BodySides:
    """:func:`body_sides` of a skeleton definition (its own lengths unless given)."""
    return body_sides(definition.names, definition.parents, definition.given_sides,
                      definition.lengths if lengths is None else lengths)


def sides_note(found: BodySides, names: Sequence[str]) -> str | None:
    """What to tell the user when pairs of limbs have no known left and right, or None.

    >>> found = BodySides((None,) * 3, (None,) * 3, (LimbPair(1, 2, False, "shape"),))
    >>> print(sides_note(found, ["pelvis", "hip_a", "hip_b"]))
    left and right unknown for hip_a / hip_b: the depth takes the body's midplane from the pair but cannot tell which way the hinges (bend) face, so the body may come out as its mirror image; set "side": "left" on one joint of each pair in SKELETON.json, or select it in the mark-up and press F
    """
    unknown = found.unknown_pairs
    if not unknown:
        return None
    listed = ", ".join(f"{names[pair.left]} / {names[pair.right]}" for pair in unknown)
    return (f"left and right unknown for {listed}: the depth takes the body's midplane from "
            f"{'these pairs' if len(unknown) > 1 else 'the pair'} but cannot tell which way the hinges (bend) face, "
            "so the body may come out as its mirror image; "
            f"set \"side\": \"left\" on one joint of each pair in SKELETON.json, or select it in the mark-up and press {SIDE_KEY}")


def next_side(side: str | None) -> str | None:
    """The side key's cycle: none, left, right, none.

    >>> next_side(None), next_side("left"), next_side("right")
    ('left', 'right', None)
    """
    return {None: LEFT, LEFT: RIGHT, RIGHT: None}[side]


def with_joint_side(definition: SkeletonDefinition, name: str, side: str | None) -> SkeletonDefinition:
    """The definition with ``side`` written on joint ``name`` (None: not written); a side
    that contradicts one written above or below it is refused (ValueError naming both).

    >>> from .skeleton_definition import JointSpec
    >>> d = SkeletonDefinition((JointSpec("hips"), JointSpec("hip_a", "hips"), JointSpec("knee_a", "hip_a", side="right")))
    >>> with_joint_side(d, "hip_a", "right").given_sides
    (None, 'right', 'right')
    >>> with_joint_side(d, "hip_a", "left")
    Traceback (most recent call last):
    ...
    ValueError: joint 'knee_a': side "right" contradicts "left" of hip_a above it (a side holds for every joint below)
    """
    joints = tuple(replace(joint, side=side) if joint.name == name else joint for joint in definition.joints)
    return replace(definition, joints=joints)


def side_markers(found: BodySides) -> list[str]:
    """A short marker per joint for the skeleton tree: ``L`` / ``R``, empty in the middle
    or where the side is unknown, ``?`` on the top of a pair without a known side.

    >>> side_markers(BodySides(("left", None, None), ("written", None, None), (LimbPair(1, 2, False, "shape"),)))
    ['L', '?', '?']
    """
    markers = ["" if side is None else side[0].upper() for side in found.sides]
    for pair in found.unknown_pairs:
        markers[pair.left] = markers[pair.right] = "?"
    return markers


def _written_above(definition: SkeletonDefinition, name: str) -> str | None:
    """The nearest joint above ``name`` with a side written on it."""
    parent = definition.joints[definition.index(name)].parent
    while parent is not None:
        joint = definition.joints[definition.index(parent)]
        if joint.side is not None:
            return joint.name
        parent = joint.parent
    return None


def cycled_side(definition: SkeletonDefinition, name: str) -> SkeletonDefinition:
    """The side key on joint ``name``: its written side goes none, left, right, none,
    skipping a side that a joint below contradicts. A joint whose side is written above it
    is refused (ValueError saying where to change it).

    >>> from .skeleton_definition import JointSpec
    >>> d = SkeletonDefinition((JointSpec("hips"), JointSpec("hip_a", "hips"), JointSpec("knee_a", "hip_a", side="right")))
    >>> cycled_side(d, "hip_a").given_sides, cycled_side(d, "hips").given_sides
    ((None, 'right', 'right'), ('right', None, 'right'))
    >>> cycled_side(cycled_side(d, "hip_a"), "knee_a")
    Traceback (most recent call last):
    ...
    ValueError: knee_a is right because hip_a is: select hip_a to change it
    """
    above = _written_above(definition, name)
    if above is not None:
        side = definition.joints[definition.index(above)].side
        raise ValueError(f"{name} is {side} because {above} is: select {above} to change it")
    side = definition.joints[definition.index(name)].side
    first_problem = None
    for _ in range(len(SIDES) + 1):
        side = next_side(side)
        try:
            return with_joint_side(definition, name, side)
        except ValueError as error:
            first_problem = first_problem or error
    raise first_problem  # unreachable: no written side never contradicts


def side_message(definition: SkeletonDefinition, name: str) -> str:
    """What the side key says it did to joint ``name``.

    >>> from .skeleton_definition import JointSpec
    >>> d = SkeletonDefinition((JointSpec("hips"), JointSpec("hip_a", "hips", side="left"), JointSpec("knee_a", "hip_a")))
    >>> side_message(d, "hip_a"), side_message(d, "hips")
    ('hip_a: side left, for it and the 1 joint below', 'hips: no side written (its name or its mirror limb decides)')
    """
    side = definition.joints[definition.index(name)].side
    if side is None:
        return f"{name}: no side written (its name or its mirror limb decides)"
    below = sum(1 for other in definition.joints if other.name != name and _descends_from(definition, other.name, name))
    return f"{name}: side {side}, for it and the {below} joint{'' if below == 1 else 's'} below" if below else f"{name}: side {side}"


def tree_markers(definition: SkeletonDefinition) -> list[tuple[str, bool]]:
    """Per joint the skeleton tree's side marker (:func:`side_markers`) and whether the
    side is written on that joint itself.

    >>> from .skeleton_definition import JointSpec
    >>> tree_markers(SkeletonDefinition((JointSpec("hips"), JointSpec("l_hip", "hips", side="left"), JointSpec("r_hip", "hips"))))
    [('', False), ('L', True), ('R', False)]
    """
    return list(zip(side_markers(definition_sides(definition)), (joint.side is not None for joint in definition.joints)))
