"""The curve family of Figs. 2-5 and operations on its curves."""


from __future__ import annotations

from dataclasses import fields, replace
from typing import Any, Callable, Iterable

import numpy as np
from numpy.typing import ArrayLike, NDArray

from ..errors import InvalidInputError
from ..pointwise import KineticsBatch, MaxSpeedBatch, kinetics
from ..robots.base import wrap_angles
from ..robots.planar import PlanarArm
from ..curves.curve import Landmark, SelfMotionCurve
from ..curves.tracing import trace_all
from ..typing import Array


def trace_family(arm: PlanarArm, targets: Iterable[float], advance: Callable[[str], None] | None = None
                 ) -> dict[float, tuple[SelfMotionCurve, ...]]:
    """Every self-motion curve of each tip target ``(x, 0)``, by x."""
    family: dict[float, tuple[SelfMotionCurve, ...]] = {}
    for x in targets:
        family[float(x)] = tuple(trace_all(arm, [float(x), 0.0]))
        if advance:
            advance(f"traced x = {x:.2f} m")
    return family


def curve_kinetics(curve: SelfMotionCurve) -> KineticsBatch:
    """The kinetics along a traced curve (raises for a curve traced without them, or a single point)."""
    if curve.kinetics is None:
        raise InvalidInputError("this curve carries no kinetics (a single point, or traced without them)")
    return curve.kinetics


def curvature_norm(curve: SelfMotionCurve) -> Array:
    """``|kappa|`` (1/rad) at every sample of a traced curve: the joint acceleration norm at 1 rad/s, (12)-(13)."""
    return np.linalg.norm(curve_kinetics(curve).curvature, axis=-1)


def flatness(curve: SelfMotionCurve, normal: ArrayLike) -> float:
    """RMS distance of the samples from the plane through the origin with ``normal`` over their RMS spread in it."""
    n = np.asarray(normal, dtype=float)
    n = n / np.linalg.norm(n)
    off = curve.q @ n
    inside = curve.q - off[:, None] * n
    return float(np.sqrt(np.mean(off**2)) / np.sqrt(np.mean(np.sum(inside**2, axis=1))))


def distinct_singular_points(curves: Iterable[SelfMotionCurve], revolute: NDArray[np.bool_]) -> dict[str, Array]:
    """The singular configurations the curves pass through, distinct modulo 2 pi, labelled S1, S2, ...

    Sorted by their wrapped coordinates, so the labels do not depend on where tracing started.
    """
    found: list[Array] = []
    for curve in curves:
        for point in curve.singular_points:
            q = wrap_angles(point.q, revolute)
            q = np.where(np.abs(q + np.pi) < 1e-9, np.pi, q)  # -pi and pi are one angle: keep +pi
            if not any(np.linalg.norm(wrap_angles(q - other, revolute)) < 1e-6 for other in found):
                found.append(q)
    found.sort(key=lambda q: tuple(np.atleast_1d(np.round(q, 6)).tolist()))
    return {f"S{i + 1}": q for i, q in enumerate(found)}


def _take(value: Any, order: NDArray[np.intp], size: int) -> Any:
    if isinstance(value, np.ndarray) and value.ndim >= 1 and value.shape[0] == size:
        return value[order]
    return value


def rolled_curve(curve: SelfMotionCurve, start_arc_length: float) -> SelfMotionCurve:
    """The closed ``curve`` restarted at its sample nearest ``start_arc_length``, arc length measured from ``start_arc_length``.

    Nothing is interpolated: the samples are reordered (the last one repeats
    the first, one lap on), arc lengths and landmark positions shifted by
    ``start_arc_length`` (so the first sample is within half a step of 0), and the
    speed-decay potential (from the curve's spline) is 0 at ``start_arc_length``.
    """
    if not curve.closed or curve.is_point or curve.kinetics is None:
        raise InvalidInputError("only a traced closed curve can be restarted elsewhere")
    size, length = curve.samples, curve.length
    start = int(np.argmin(np.abs(curve.arc_length[:-1] - start_arc_length)))
    order = np.r_[np.arange(start, size - 1), np.arange(0, start), start]
    lap = np.r_[np.zeros(size - 1 - start), np.ones(start), 1.0]
    q = curve.q[order] + lap[:, None] * (curve.q[-1] - curve.q[0])
    kin = curve.kinetics
    moved = {f.name: _take(getattr(kin, f.name), order, size) for f in fields(KineticsBatch) if f.name != "max_speed"}
    speeds = MaxSpeedBatch(**{f.name: _take(getattr(kin.max_speed, f.name), order, size)
                              for f in fields(MaxSpeedBatch)})
    moved["q"] = q

    def shift(marks: list[Landmark]) -> list[Landmark]:
        return sorted((replace(m, arc_length=float(np.mod(m.arc_length - start_arc_length, length))) for m in marks),
                      key=lambda m: m.arc_length)

    return replace(
        curve, q=q, arc_length=curve.arc_length[order] + lap * length - start_arc_length,
        task_error=curve.task_error[order], within_limits=curve.within_limits[order],
        kinetics=KineticsBatch(**moved, max_speed=speeds),
        curvature_extrema=shift(curve.curvature_extrema), stable_points=shift(curve.stable_points),
        unstable_points=shift(curve.unstable_points),
        singular_points=[replace(p, arc_length=float(np.mod(p.arc_length - start_arc_length, length)))
                         for p in curve.singular_points],
    )


def landmark_table(arm: PlanarArm, curve: SelfMotionCurve, origin: float, speed: float) -> list[dict[str, Any]]:
    """A..D (and their mirror images A'..D') with the kinetics there at ``speed`` rad/s."""
    rows = []
    for mark in curve.curvature_extrema:
        kin = kinetics(arm, mark.q, joint_limits="ignore")
        curvature = float(np.linalg.norm(kin.curvature))
        rows.append({
            "label": mark.label, "kind": mark.kind, "arc_length": mark.arc_length,
            "arc_from_A": float(np.mod(mark.arc_length - origin, curve.length)),
            "q": mark.q, "q_deg": np.degrees(wrap_angles(mark.q, arm.revolute)),
            "curvature": curvature, "radius_of_curvature": 1.0 / curvature if curvature > 0 else None,
            "acceleration_norm": speed**2 * curvature,
            "inertial_torque_norm": speed**2 * float(np.linalg.norm(kin.torque_inertial)),
            "coriolis_torque_norm": speed**2 * float(np.linalg.norm(kin.torque_coriolis)),
            "total_torque_norm": float(np.linalg.norm(kin.torque_at(speed))),
            "speed_decay_rate": float(kin.speed_decay_rate),
        })
    return rows

