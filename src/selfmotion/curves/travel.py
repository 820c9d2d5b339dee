"""The direction of travel along a self-motion curve: ``"+"`` along the oriented null vector ``u``, ``"-"``
against it (docs/conventions.md, "Orientation of the null vector"). One type and one parser for every
function that takes it (:func:`~selfmotion.simulation.run.initial_self_motion`, the speed law, the fastest
self-motion, the paper's runs).
"""

from __future__ import annotations

from typing import Literal

from ..errors import InvalidInputError

#: ``"+"``: along ``u`` (``qd = +s u``, s > 0); ``"-"``: against it.
Direction = Literal["+", "-"]

#: Both directions, ``"+"`` first.
DIRECTIONS: tuple[Direction, ...] = ("+", "-")


def direction_sign(direction: object, name: str = "direction") -> float:
    """+1.0 for ``"+"``, -1.0 for ``"-"``; anything else is an :class:`~selfmotion.errors.InvalidInputError`."""
    if direction == "+":
        return 1.0
    if direction == "-":
        return -1.0
    raise InvalidInputError(f"{name} must be '+' (along the oriented null vector u) or '-' (against it), got {direction!r}")
