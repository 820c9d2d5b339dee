"""The whole reproduction: :func:`reproduce`."""


from __future__ import annotations

import os
import shutil
import sys
import time
from dataclasses import fields
from pathlib import Path
from typing import Any

import numpy as np

from ..errors import InvalidInputError
from ..io import publish_folder, staging_folder, write_json, write_text
from ..robots.planar import paper_arm
from .claims import (
    claims_fig2,
    claims_fig3,
    claims_fig4,
    claims_fig5,
    claims_fig6,
    claims_fig7,
)
from .curves import distinct_singular_points, landmark_table, rolled_curve, trace_family
from .figures import (FigureWriter, figure_2_and_3, figure_4, figure_5, figure_animations, figure_simulation,
                      interactive_report)
from .points import choose_stable_point, choose_unstable_point
from .report import chosen_entry, curve_entry, markdown_report, outcome_entry
from .runs import SimulationJob, outcome, run_simulations
from .results import Claim, PaperReport
from .settings import DIRECTIONS, PAPER, PaperSettings


def reproduce(out_dir: str | os.PathLike[str], progress: bool = True, settings: PaperSettings | None = None
              ) -> PaperReport:
    """Reproduce Figs. 2-7 of the paper into ``out_dir`` (created if needed); see the module doc.

    Every file is first written into a staging folder next to ``out_dir``
    (:func:`selfmotion.io.staging_folder`) and moved into ``out_dir`` only once
    all are written (:func:`selfmotion.io.publish_folder`; ``report.json`` and
    ``report.md`` last): an interrupted or failed run leaves ``out_dir`` as it
    was, with no partial set of figures.

    Args:
        out_dir: output folder (its parent must exist).
        progress: show a tqdm progress bar on stderr.
        settings: what to compute (default :class:`PaperSettings`).

    Returns:
        a :class:`PaperReport` (its ``data`` is what ``report.json`` holds).

    Raises:
        OutputError: ``out_dir`` cannot be created or written (checked before the computation).
        InvalidInputError: inconsistent ``settings``.
    """
    settings = settings or PaperSettings()
    started = time.perf_counter()
    out = Path(out_dir)
    arm = paper_arm()
    targets = tuple(sorted(set(settings.targets) | {settings.singular_target}))
    if settings.highlight_target not in settings.targets:
        raise InvalidInputError(f"highlight_target {settings.highlight_target} must be one of targets {settings.targets}")
    jobs_count = 2 * len(DIRECTIONS) * len(settings.schemes)
    from tqdm.auto import tqdm

    staging = staging_folder(out)  # fails now, not after the computation, if the folder cannot be made
    progress_bar = tqdm(total=len(targets) + jobs_count + 8, desc="selfmotion paper", unit="step", file=sys.stderr,
                        leave=True, disable=not progress)

    def bar(message: str) -> None:
        progress_bar.set_postfix_str(message, refresh=False)
        progress_bar.update(1)

    try:
        family = trace_family(arm, targets, bar)
        singular = distinct_singular_points(family[settings.singular_target], arm.revolute)
        highlight = family[settings.highlight_target][0]
        if not highlight.closed or highlight.kinetics is None:
            raise InvalidInputError(f"the x = {settings.highlight_target:.2f} m curve did not close: {highlight.stop_reason}")
        stable = choose_stable_point(highlight, settings.speed, settings.stable_duration, settings.speed_cap)
        unstable = choose_unstable_point(highlight, settings.speed, settings)
        jobs = [
            SimulationJob(point, d, s, chosen.q, settings.speed, chosen.duration, settings.rtol,
                 int(round(chosen.duration * settings.samples_per_second)) + 1, settings.speed_cap)
            for point, chosen in (("E", stable), ("F", unstable)) for d in DIRECTIONS for s in settings.schemes
        ]
        runs = run_simulations(jobs, bar)
        outcomes = tuple(outcome(point, chosen, d, s, runs[(point, d, s)], highlight)
                         for point, chosen in (("E", stable), ("F", unstable)) for d in DIRECTIONS
                         for s in settings.schemes)

        writer = FigureWriter(staging)
        figures = figure_2_and_3(writer, family, settings, singular)
        bar("Figs. 2 and 3")
        origin = next(m.arc_length for m in highlight.curvature_extrema if m.label == "A")
        fig4_curve = rolled_curve(highlight, origin)
        figures["fig4"] = figure_4(writer, fig4_curve, settings.speed, settings)
        bar("Fig. 4")
        figures["fig5"] = figure_5(writer, family, settings)
        bar("Fig. 5")
        figures["fig6"] = figure_simulation(
            writer, "fig6", "E", stable, runs, settings,
            f"Fig. 6  From the stable point {stable.label} (x = {stable.target_x:.2f} m curve): "
            f"{settings.speed:g} rad/s of self-motion, tip held still")
        bar("Fig. 6")
        figures["fig7"] = figure_simulation(
            writer, "fig7", "F", unstable, runs, settings,
            f"Fig. 7  From the unstable point {unstable.label} (x = {unstable.target_x:.2f} m curve): "
            f"{settings.speed:g} rad/s of self-motion, tip held still")
        bar("Fig. 7")
        figures["interactive"] = interactive_report(writer, family, fig4_curve, stable, unstable, runs, settings)
        bar("report.html")
        figures["animations"] = figure_animations(writer, fig4_curve, unstable, runs, settings)

        claims = (claims_fig2(arm, family, settings, singular) + claims_fig3(arm, family, settings)
                  + claims_fig4(highlight, runs) + claims_fig5(family, settings)
                  + claims_fig6(outcomes, runs, stable) + claims_fig7(outcomes, runs, unstable))
        if settings.mujoco_control_rate is not None and "torque-min" in settings.schemes:
            from .mujoco_claims import claims_mujoco

            claims = claims + claims_mujoco(stable, unstable, runs, settings)
            bar("MuJoCo re-runs")
        figures["report"] = {"markdown": "report.md", "json": "report.json"}
        data: dict[str, Any] = {
            "paper": PAPER,
            "arm": {"name": arm.name, "lengths": arm.lengths, "masses": arm.masses, "gravity": arm.gravity_acceleration},
            "settings": {f.name: getattr(settings, f.name) for f in fields(PaperSettings)},
            "curves": [curve_entry(arm, x, i, c, with_points=x in settings.targets)
                       for x, curves in sorted(family.items()) for i, c in enumerate(curves)],
            "singular_configurations": [{"label": label, "q": q, "q_deg": np.degrees(q), "tip": arm.task(q)}
                                        for label, q in singular.items()],
            "landmarks": landmark_table(arm, highlight, origin, settings.speed),
            "simulations": {"stable_point": chosen_entry(arm, stable), "unstable_point": chosen_entry(arm, unstable),
                            "runs": [outcome_entry(o) for o in outcomes]},
            "claims": [{f.name: getattr(c, f.name) for f in fields(Claim)} for c in claims],
            "figures": figures,
        }
        data["elapsed_seconds"] = time.perf_counter() - started
        md = write_text(staging / "report.md", markdown_report(data))
        data["files"] = [p.name for p in writer.files] + ["report.md", "report.json"]
        js = write_json(staging / "report.json", data)
        publish_folder(staging, out, last=("report.md", "report.json"))
        bar("report")
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    finally:
        progress_bar.close()
    files = tuple(out / path.relative_to(staging) for path in writer.files + [md, js])
    return PaperReport(
        out_dir=out, files=files, settings=settings, curves=family, singular_points=singular,
        stable_point=stable, unstable_point=unstable, runs=runs, simulations=outcomes, claims=tuple(claims),
        data=data, elapsed=time.perf_counter() - started,
    )
