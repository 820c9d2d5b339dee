"""The tracer's self-check: the steps where the step size matters, traced again at half the step.

A traced curve is a chain of steps of arc ``h_i``, each ending on the task
(Newton's corrector), so the error of the reported length is the sum of the
steps' arc errors ``eps_i``: how far along the curve each step's end lies from
``sigma_i + h_i``. Classical Runge-Kutta has local error O(h^5): two steps of
``h_i / 2`` from the same sample end ``eps_i / 16`` off, so the distance ``d_i``
between the two ends is ``15/16 eps_i`` (Richardson) and ``eps_i = 16/15 d_i``.

:func:`check_samples` re-traces, at half the step, the steps where that error
can be largest: the :data:`CHECK_SEGMENTS` largest turns of the tangent, the
:data:`CHECK_SEGMENTS` largest changes of curvature, the steps across singular
points, the first and the last (closing) step. It bounds the length's error by
``length * max_i(16/15 d_i / h_i)`` (every step as bad as the worst checked) and
checks that the curve meets its start only at its end (a missed closure counts
a lap twice). The result is a :class:`~selfmotion.curves.continuation.TracingCheck`;
:func:`selfmotion.curves.tracing.trace` raises :class:`~selfmotion.errors.TracingCheckError`
when it fails. It costs about ``4 * CHECK_SEGMENTS + 8`` steps, not a second trace.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from .continuation import CHECK_TOLERANCE, CLOSURE_GAP, ContinuationSamples, TracingCheck
from .step import Stepper
from ..robots.base import wrap_angles

#: Steps re-checked at half the step: this many with the largest turn, as many with the largest change of curvature.
CHECK_SEGMENTS = 8
#: Richardson's factor for classical Runge-Kutta (order 4): the full step's error is this times ``d``.
RICHARDSON = 16.0 / 15.0


def check_samples(tracer: Stepper, samples: ContinuationSamples, max_turn: float) -> TracingCheck:
    """The self-check of a traced curve (see the module doc); ``max_turn`` is the trace's (rad)."""
    points, arcs, tangents = samples.points, samples.arcs, samples.tangents
    length = float(arcs[-1])
    tolerance = max(CHECK_TOLERANCE * length, 1e-9)
    steps = np.diff(arcs)
    first_return = _meets_start_only_at_its_end(samples, tracer.arm.revolute, max_turn)
    chosen = _segments(samples)
    worst, correction, closing_ok = 0.0, 0.0, samples.closed
    for i in chosen:
        h = float(steps[i])
        half = tracer.step(points[i], tangents[i], 0.5 * h)
        end = tracer.step(half.q, half.tangent, 0.5 * h) if half is not None else None
        if end is None:
            worst = math.inf
            closing_ok = closing_ok and i != steps.size - 1
            continue
        gap = points[i + 1] - end.q
        worst = max(worst, RICHARDSON * math.sqrt(float(gap @ gap)) / h)
        correction += RICHARDSON * float(gap @ tangents[i + 1])
        if i == steps.size - 1 and samples.closed:
            closing_ok = math.sqrt(float(gap @ gap)) <= CLOSURE_GAP * h
    difference = length * worst if first_return else math.inf
    return TracingCheck(length, length + correction, bool(closing_ok), difference, tolerance,
                        bool(difference <= tolerance and (closing_ok or not samples.closed)), len(chosen),
                        first_return)


def _segments(samples: ContinuationSamples) -> list[int]:
    """Indices of the steps to re-check: largest turns, largest changes of curvature, singular points, the ends."""
    arcs, tangents = samples.arcs, samples.tangents
    steps = np.diff(arcs)
    if steps.size == 0:
        return []
    turns = np.arccos(np.clip(np.sum(tangents[1:] * tangents[:-1], axis=1), -1.0, 1.0))
    rate = turns / np.maximum(steps, 1e-300)
    change = np.zeros(steps.size)
    if steps.size > 1:
        jump = np.abs(np.diff(rate))
        change[1:] = jump
        change[:-1] = np.maximum(change[:-1], jump)
    change *= steps
    usable = steps > 1e-12  # repeated samples (a landing of zero arc) have nothing to re-check
    chosen = {0, steps.size - 1}
    for score in (turns, change):
        ranked = np.argsort(-np.where(usable, score, -np.inf), kind="stable")
        chosen.update(int(i) for i in ranked[:CHECK_SEGMENTS])
    for sigma, _ in samples.singular:
        chosen.add(int(np.clip(np.searchsorted(arcs, sigma) - 1, 0, steps.size - 1)))
    return sorted(i for i in chosen if usable[i])


def _meets_start_only_at_its_end(samples: ContinuationSamples, revolute: NDArray[np.bool_], max_turn: float) -> bool:
    """Whether no chord but the first two and (closed) the last two passes the start within its sagitta.

    A step ``h`` whose tangent turns by at most ``max_turn`` leaves its chord by at most
    ``h max_turn / 8``; ``h max_turn / 4 + 1e-7`` rad allows for it and for Newton's tolerance
    (modulo 2 pi in revolute joints). A curve that passes its start again before its end
    has missed the closure: it counts a lap (or more) twice.
    """
    points = samples.points
    offsets = wrap_angles(points - points[0], revolute)
    chords = np.diff(points, axis=0)
    last = chords.shape[0] - (2 if samples.closed else 0)
    if last <= 2:
        return True
    starts, chords = offsets[2:last], chords[2:last]
    lengths = np.linalg.norm(chords, axis=1)
    along = np.clip(-np.sum(starts * chords, axis=1) / np.maximum(lengths**2, 1e-300), 0.0, 1.0)
    distances = np.linalg.norm(starts + along[:, None] * chords, axis=1)
    return not bool(np.any(distances <= lengths * min(max_turn, 1.0) / 4 + 1e-7))
