"""The paper's claims, each checked against the computed numbers."""


from __future__ import annotations

from typing import Mapping, Sequence

import numpy as np

from ..robots.base import wrap_angles
from ..robots.planar import PlanarArm
from ..simulation.run import SimulationResult
from ..curves.curve import Landmark, SelfMotionCurve
from ..typing import Array
from .curves import curvature_norm, curve_kinetics, flatness
from .results import ChosenPoint, Claim, SimulationOutcome
from .settings import VIEW_321, PaperSettings


def _verdict(ok: bool, partly: bool = False) -> str:
    return "supported" if ok else ("partly supported" if partly else "contradicted")


def _fmt(value: float | None, digits: int = 3) -> str:
    return "none" if value is None else f"{value:.{digits}g}"


def _when(time_s: float | None) -> str:
    return "never" if time_s is None else f"{time_s:.4g} s"


def _geometric_curvature(curve: SelfMotionCurve) -> Array:
    """``|d^2 q / dsigma^2|`` of the traced samples (a periodic spline through them): independent of (12)."""
    from scipy.interpolate import CubicSpline

    drift = (curve.q[-1] - curve.q[0]) * (curve.arc_length / curve.arc_length[-1])[:, None]
    spline = CubicSpline(curve.arc_length, curve.q - drift, bc_type="periodic")
    return np.linalg.norm(spline(curve.arc_length, 2), axis=-1)


def _weights(curve: SelfMotionCurve) -> Array:
    return np.gradient(curve.arc_length)


def claims_fig2(arm: PlanarArm, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings,
                singular: Mapping[str, Array]) -> list[Claim]:
    """Fig. 2: a point at full reach, S1..S3 on x = 1, rho -> 0 near them, straight x = 1 lines, wide rho range."""
    out = []
    far = family[max(settings.targets)]
    point = far[0]
    out.append(Claim(
        "Fig. 2", f"the x = {max(settings.targets):.2f} m curve (full reach) is a single point at the origin",
        _verdict(len(far) == 1 and point.is_point and float(np.max(np.abs(wrap_angles(point.q[0], arm.revolute)))) < 1e-3),
        f"{len(far)} curve(s); single point: {point.is_point}; q = {np.round(np.degrees(point.q[0]), 4).tolist()} deg",
    ))
    reach_ok = all(np.linalg.norm(arm.task(q) - [settings.singular_target, 0.0]) < 1e-6 for q in singular.values())
    ranks = [int(np.linalg.matrix_rank(arm.jacobian(q), tol=1e-6)) for q in singular.values()]
    described = "; ".join(f"{label} = {np.round(np.degrees(q), 3).tolist()} deg" for label, q in singular.items())
    out.append(Claim(
        "Fig. 2", f"the x = {settings.singular_target:.2f} m self-motion passes through three internal singular "
                  "configurations S1..S3 (reach of one link length)",
        _verdict(len(singular) == 3 and reach_ok and all(r < arm.m for r in ranks)),
        f"{len(family[settings.singular_target])} curves at x = {settings.singular_target:.2f} m meet at "
        f"{len(singular)} distinct singular configurations ({described}); Jacobian ranks {ranks}; "
        f"tip at ({settings.singular_target:.2f}, 0) m: {reach_ok}",
    ))
    outer = family[min(settings.targets)][0]
    kappa = curvature_norm(outer)
    peaks = [m for m in outer.curvature_extrema if m.kind == "curvature-max"]
    distances = [min(float(np.degrees(np.linalg.norm(wrap_angles(m.q - s, arm.revolute)))) for s in singular.values())
                 for m in peaks]
    max_by_x = {x: float(np.max(curvature_norm(c[0]))) for x, c in family.items()
                if x in settings.targets and c[0].kinetics is not None}
    xs = sorted(max_by_x)
    near_ok = bool(distances) and max(distances) < 15.0 and max_by_x[xs[0]] > 3 * max_by_x[settings.highlight_target]
    out.append(Claim(
        "Fig. 2", "near the singular configurations the radius of curvature approaches zero "
                  "(accelerations and torques grow without bound to keep the tip still)",
        _verdict(near_ok),
        f"the outermost curve (x = {xs[0]:.2f} m) has its {len(peaks)} curvature maxima "
        f"({', '.join(f'{m.value:.3g}' for m in peaks)} 1/rad, rho down to {1 / max(kappa):.3g} rad) within "
        f"{max(distances):.1f} deg of an S point; largest curvature by x: "
        + ", ".join(f"{x:.2f}: {max_by_x[x]:.3g}" for x in xs),
    ))
    lines = family[settings.singular_target]
    straight = [float(np.median(curvature_norm(c))) for c in lines if c.kinetics is not None]
    out.append(Claim(
        "Fig. 2", "away from S1..S3 the x = 1 curve is nearly linear (needs virtually no acceleration)",
        _verdict(bool(straight) and max(straight) < 1e-6),
        f"median |kappa| on the {len(lines)} x = {settings.singular_target:.2f} m curves: "
        + ", ".join(f"{v:.2g}" for v in straight) + " 1/rad (straight lines in joint space)",
    ))
    ratios = {x: float(np.max(curvature_norm(c[0])) / np.min(curvature_norm(c[0])))
              for x, c in family.items() if x in settings.targets and c[0].kinetics is not None}
    out.append(Claim(
        "Fig. 2", "the radius of curvature varies widely along the curves",
        _verdict(min(ratios.values()) > 2.0),
        "max/min curvature ratio by x: " + ", ".join(f"{x:.2f}: {r:.3g}" for x, r in sorted(ratios.items())),
    ))
    return out


def claims_fig3(arm: PlanarArm, family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> list[Claim]:
    """Fig. 3: the curves nearly lie in planes normal to [3 2 1] (more so at longer reach); J(0) columns 3 : 2 : 1."""
    flat = {x: flatness(c[0], VIEW_321) for x, c in sorted(family.items())
            if x in settings.targets and not c[0].is_point}
    xs = list(flat)
    decreasing = all(flat[a] > flat[b] for a, b in zip(xs, xs[1:]))
    column_ratio = arm.jacobian(np.zeros(arm.n))[1]
    return [
        Claim("Fig. 3", "the curves tend to lie in a plane with normal [3 2 1], particularly at reaches farther "
                        "from the base",
              _verdict(decreasing and flat[xs[-1]] < 0.05, partly=flat[xs[-1]] < 0.05),
              "RMS distance from the plane through the origin normal to [3 2 1], over the RMS spread in it: "
              + ", ".join(f"x = {x:.2f}: {v:.3f}" for x, v in flat.items())
              + (" (falls monotonically with reach)" if decreasing else " (not monotonic in reach)")),
        Claim("Fig. 3", "at full extension the columns of J are in the ratio 3 : 2 : 1",
              _verdict(np.allclose(column_ratio / column_ratio[-1], [3.0, 2.0, 1.0])),
              f"J(0) row 2 = {np.round(column_ratio, 12).tolist()} "
              f"(row 1 = {np.round(arm.jacobian(np.zeros(arm.n))[0], 12).tolist()})"),
    ]


def claims_fig4(curve: SelfMotionCurve, runs: Mapping[tuple[str, str, str], SimulationResult]) -> list[Claim]:
    """Fig. 4: |qdd| = 1/rho (vs. the samples' geometry), A..D, inertial vs. Coriolis torque, direction independence."""
    kin = curve_kinetics(curve)
    kappa = curvature_norm(curve)
    geometric = _geometric_curvature(curve)
    error = float(np.max(np.abs(geometric - kappa)) / np.max(kappa))
    inertial = np.linalg.norm(kin.torque_inertial, axis=-1)
    coriolis = np.linalg.norm(kin.torque_coriolis, axis=-1)
    total = np.linalg.norm(kin.sustaining_torque, axis=-1)
    weights = _weights(curve)
    mediated = float(np.sum(weights * (total < inertial)) / np.sum(weights))
    share = float(np.median(coriolis / inertial))
    correlation = float(np.corrcoef(total, inertial)[0, 1])
    maxima = [m for m in curve.curvature_extrema if m.kind == "curvature-max"]
    minima = [m for m in curve.curvature_extrema if m.kind == "curvature-min"]
    out = [
        Claim("Fig. 4", "at 1 rad/s the joint acceleration norm equals the curvature 1/rho of the self-motion curve",
              _verdict(error < 1e-3),
              f"|kappa| from (12) vs. the second derivative of a spline through the traced samples: largest "
              f"difference {error:.2g} of max |kappa| over {curve.samples} samples"),
        Claim("Fig. 4", "A..D are the points of maximum and minimum curvature (acceleration) of the x = 2.00 m curve",
              _verdict(len(maxima) >= 2 and len(minima) >= 2),
              f"{len(maxima)} maxima ({', '.join(f'{m.label} {m.value:.3g}' for m in maxima)} 1/rad) and "
              f"{len(minima)} minima ({', '.join(f'{m.label} {m.value:.3g}' for m in minima)} 1/rad); "
              "the curve is symmetric under q -> -q (the mirrored arm), so A'..D' repeat A..D"),
        Claim("Fig. 4", "inertial torques (from the curvature) dominate the total torque, while Coriolis/centripetal "
                        "torques are significant and typically mediate (partly cancel) them",
              _verdict(mediated > 0.5 and share > 0.2 and correlation > 0.5, partly=mediated > 0.5 or correlation > 0.5),
              f"|t| < |H kappa| on {100 * mediated:.0f}% of the arc; median |c'|/|H kappa| = {share:.2f}; "
              f"correlation of |t| with |H kappa| = {correlation:.2f}; |t| ranges {total.min():.3g}..{total.max():.3g} "
              f"N m, |H kappa| {inertial.min():.3g}..{inertial.max():.3g} N m"),
    ]
    pairs = [(runs[(p, "+", "pseudoinverse")].torque_norm[0], runs[(p, "-", "pseudoinverse")].torque_norm[0])
             for p in ("E", "F") if (p, "+", "pseudoinverse") in runs and (p, "-", "pseudoinverse") in runs]
    if pairs:
        gap = max(abs(a - b) / max(a, b) for a, b in pairs)
        out.append(Claim("Fig. 4", "the torque that sustains a self-motion does not depend on its direction",
                         _verdict(gap < 1e-9),
                         "simulated |tau(0)| along +u vs -u (pseudoinverse) at E and F: "
                         + ", ".join(f"{a:.6g} vs {b:.6g}" for a, b in pairs) + f" (relative gap {gap:.1e})"))
    return out


def _signs_around(curve: SelfMotionCurve, mark: Landmark) -> tuple[float, float]:
    """``k`` at the samples just before and just after a landmark."""
    decay = curve_kinetics(curve).speed_decay_rate
    i = int(np.searchsorted(curve.arc_length, mark.arc_length))
    return float(decay[max(i - 1, 0)]), float(decay[min(i, curve.samples - 1)])


def claims_fig5(family: Mapping[float, Sequence[SelfMotionCurve]], settings: PaperSettings) -> list[Claim]:
    """Fig. 5: the curves split into cw/ccw arcs bounded by alternating E and F; E are valleys, F ridges."""
    curves = [(x, c[0]) for x, c in sorted(family.items()) if x in settings.targets and not c[0].is_point]
    counts = {x: (len(c.stable_points), len(c.unstable_points)) for x, c in curves}
    alternate, valleys, ridges = True, 0, 0
    valley_ok, ridge_ok = True, True
    for _, curve in curves:
        marks = sorted(curve.stable_points + curve.unstable_points, key=lambda m: m.arc_length)
        kinds = [m.kind for m in marks]
        if any(a == b for a, b in zip(kinds, kinds[1:] + kinds[:1])):
            alternate = False
        for mark in curve.stable_points:
            before, after = _signs_around(curve, mark)
            valleys += 1
            valley_ok &= before < 0 < after  # -k u points toward E from both sides
        for mark in curve.unstable_points:
            before, after = _signs_around(curve, mark)
            ridges += 1
            ridge_ok &= before > 0 > after
    total_e = sum(e for e, _ in counts.values())
    total_f = sum(f for _, f in counts.values())
    return [
        Claim("Fig. 5", "each curve splits into arcs where the torque-reducing homogeneous acceleration points one "
                        "way (cw) or the other (ccw); the boundaries are stable points E and unstable points F",
              _verdict(total_e > 0 and all(e == f for e, f in counts.values()) and alternate),
              f"{total_e} E and {total_f} F points on the {len(curves)} traced curves ("
              + ", ".join(f"x = {x:.2f}: {e} E / {f} F" for x, (e, f) in counts.items())
              + "); E and F alternate along every curve" + ("" if alternate else " EXCEPT some")),
        Claim("Fig. 5", "at E the torque-reducing accelerations on both sides point toward it (a valley); at F they "
                        "point away (a ridge)",
              _verdict(valley_ok and ridge_ok),
              f"sign of k just before/after: {valleys} E points with k < 0 before and k > 0 after: {valley_ok}; "
              f"{ridges} F points with k > 0 before and k < 0 after: {ridge_ok}"),
    ]


def _humps(result: SimulationResult, threshold: float = 0.01) -> int:
    """Interior local maxima of the speed that rise more than ``threshold`` (relative) above the preceding minimum."""
    speed = result.speed
    count, low = 0, speed[0]
    for i in range(1, len(speed) - 1):
        low = min(low, speed[i])
        if speed[i] >= speed[i - 1] and speed[i] > speed[i + 1] and speed[i] > low * (1 + threshold):
            count += 1
            low = speed[i]
    return count


def claims_fig6(outcomes: Sequence[SimulationOutcome], runs: Mapping[tuple[str, str, str], SimulationResult],
                chosen: ChosenPoint) -> list[Claim]:
    """Fig. 6: from E both norms fall either way, one direction has a hump; and the speed law matches every run."""
    tm = {o.direction: o for o in outcomes if o.point == "E" and o.scheme == "torque-min"}
    pinv = {o.direction: o for o in outcomes if o.point == "E" and o.scheme == "pseudoinverse"}
    falls = {d: (o.final_speed < o.initial_speed and o.final_torque < pinv[d].initial_torque
                 and o.peak_speed <= o.initial_speed * (1 + 1e-6)) for d, o in tm.items()}
    humps = {d: _humps(runs[("E", d, "torque-min")]) for d in tm}
    evidence = "; ".join(
        f"{d}u: |qd| {o.initial_speed:.3g} -> {o.final_speed:.3g} rad/s (peak {o.peak_speed:.3g}), |tau| "
        f"{pinv[d].initial_torque:.3g} -> {o.final_torque:.3g} N m in {o.final_time:.3g} s "
        f"(pseudoinverse ends at {pinv[d].final_torque:.3g} N m)" for d, o in tm.items())
    out = [
        Claim("Fig. 6", f"from the stable point E ({chosen.label}) torque minimization reduces both the joint velocity "
                        "norm and the torque norm, whichever the direction of the self-motion",
              _verdict(all(falls.values()), partly=any(falls.values())), evidence),
        Claim("Fig. 6", "in one direction the velocity norm shows a small hump where the sign of (20) changes",
              _verdict(sum(1 for h in humps.values() if h) == 1, partly=any(humps.values())),
              "interior local maxima of |qd| under torque minimization: "
              + ", ".join(f"{d}u: {h}" for d, h in humps.items())),
    ]
    law = [(o, o.speed_law_final_speed) for o in outcomes if o.speed_law_final_speed is not None]
    if law:
        worst = max(abs(o.final_speed - predicted) / predicted for o, predicted in law)
        out.append(Claim("Fig. 6/7", "(beyond the paper) the speed law |s|(sigma) = |s0| exp(-(Phi(sigma) - Phi(sigma0))) "
                                     "predicts the torque-minimizing self-motion speed without integrating in time",
                         _verdict(worst < 1e-4),
                         "simulated vs speed-law final speed: " + ", ".join(
                             f"{o.point} {o.direction}u {o.final_speed:.6g} vs {predicted:.6g}" for o, predicted in law)
                         + f" (largest relative gap {worst:.1e})"))
    return out


def _early_torque_ratio(result: SimulationResult, reference: SimulationResult) -> tuple[float | None, float]:
    """When ``result``'s torque norm first exceeds ``reference``'s (s; None if never), and the lowest ratio
    of the two before that (the first sample, where both start alike, excluded)."""
    ratio = result.torque_norm[1:] / np.interp(result.t[1:], reference.t, reference.torque_norm)
    above = np.nonzero(ratio > 1.0)[0]
    before = ratio[:above[0]] if above.size else ratio
    return (float(result.t[1 + above[0]]) if above.size else None), (float(before.min()) if before.size else 1.0)


def claims_fig7(outcomes: Sequence[SimulationOutcome], runs: Mapping[tuple[str, str, str], SimulationResult],
                chosen: ChosenPoint) -> list[Claim]:
    """Fig. 7: from F torque minimization first lowers the torque, then speeds up and diverges; the stabilized remedy."""
    tm = {o.direction: o for o in outcomes if o.point == "F" and o.scheme == "torque-min"}
    pinv = {o.direction: o for o in outcomes if o.point == "F" and o.scheme == "pseudoinverse"}
    stab = {o.direction: o for o in outcomes if o.point == "F" and o.scheme == "stabilized"}
    early = {d: _early_torque_ratio(runs[("F", d, "torque-min")], runs[("F", d, "pseudoinverse")]) for d in tm}
    lowered = {d: lowest < 0.95 for d, (_, lowest) in early.items()}
    sped_up = {d: o.peak_speed > 1.05 * o.initial_speed for d, o in tm.items()}
    ratio = {d: o.peak_torque / pinv[d].peak_torque for d, o in tm.items()}
    diverged = {d: o.divergence_time for d, o in tm.items()}
    out = [
        Claim("Fig. 7", f"from the unstable point F ({chosen.label}) torque minimization first lowers the torque",
              _verdict(all(lowered.values()), partly=any(lowered.values())),
              f"k = 0 at F, so both schemes start with the same torque ({tm['+'].initial_torque:.3g} N m); then "
              + "; ".join(f"{d}u: torque minimization needs less torque than the pseudoinverse (down to "
                          f"{100 * lowest:.0f}% of it) until t = {_fmt(crossing)} s" for d, (crossing, lowest) in early.items())),
        Claim("Fig. 7", "... then the self-motion speeds up, whichever its direction",
              _verdict(all(sped_up.values()), partly=any(sped_up.values())),
              "; ".join(f"{d}u: peak |qd| {o.peak_speed:.3g} rad/s at t = {o.peak_speed_time:.3g} s, final "
                        f"{o.final_speed:.3g} rad/s at t = {o.final_time:.3g} s" for d, o in tm.items())),
        Claim("Fig. 7", "... and the torque eventually becomes physically unachievable",
              _verdict(all(v is not None for v in diverged.values()),
                       partly=any(v is not None for v in diverged.values()) or max(ratio.values()) > 3.0),
              "; ".join(f"{d}u: peak |tau| {o.peak_torque:.3g} N m at t = {o.peak_torque_time:.3g} s "
                        f"({ratio[d]:.3g}x the pseudoinverse's peak {pinv[d].peak_torque:.3g} N m), "
                        + (f"diverged at t = {diverged[d]:.4g} s (speed law: {_fmt(chosen.predicted_divergence[d], 4)} s)"
                           if diverged[d] is not None else
                           f"no divergence (speed law: {_when(chosen.predicted_divergence[d])})")
                        for d, o in tm.items())),
    ]
    if stab:
        capped = {d: o.peak_speed <= o.initial_speed * (1 + 1e-6) and o.status == "completed" for d, o in stab.items()}
        out.append(Claim("Fig. 7", "the remedy: applying the torque-minimizing acceleration only where (20) says it is "
                                   "stable keeps the self-motion from building up",
                         _verdict(all(capped.values())),
                         "; ".join(f"{d}u stabilized: peak |qd| {o.peak_speed:.3g} rad/s, final {o.final_speed:.3g} "
                                   f"rad/s, peak |tau| {o.peak_torque:.3g} N m (pseudoinverse {pinv[d].peak_torque:.3g})"
                                   for d, o in stab.items())))
    return out

