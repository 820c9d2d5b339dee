"""``selfmotion paper``: reproduce every figure of the paper (Figs. 2-7) with report.md / report.json."""

from __future__ import annotations

import argparse
import sys
from collections import Counter

from .common import HelpFormatter

#: Where the figures go unless ``--out`` says otherwise (git-ignored in the repository).
DEFAULT_OUT = "paper-output"

EXAMPLE = "selfmotion paper --out paper-output"


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser(
        "paper",
        help="reproduce the paper's Figs. 2-7 (PNG, SVG, CSV) with a report of its claims",
        description=(
            "Reproduce every figure of Maciejewski (1991) with the paper's arm (three 1 m, 10 kg rods, no gravity): "
            "Fig. 2 the self-motion curves for tip targets x = 1.01 .. 3.00 m in joint space (S1..S3 on x = 1.00), "
            "Fig. 3 the same along [3 2 1] with A..D of x = 2.00, Fig. 4 acceleration, inertial and total torque "
            "around x = 2.00 at 1 rad/s, Fig. 5 the direction of the torque-reducing acceleration with every E and F, "
            "Figs. 6 and 7 simulations from an E and an F (pseudoinverse, torque minimization, stabilized). "
            "Each figure as PNG and SVG with its data as CSV, plus report.md and report.json: lengths, landmarks, "
            "loop integrals, per-lap speed factors, simulation outcomes and each claim of the paper with the "
            f"verdict computed from the data. Example: {EXAMPLE}"
        ),
        formatter_class=HelpFormatter,
    )
    parser.add_argument("--out", default=DEFAULT_OUT, metavar="DIR", help="output folder (created if needed; its parent must exist); "
                             "written whole: every file appears at the end, none if interrupted")
    parser.add_argument("--no-progress", action="store_true", help="do not show the progress bar on stderr")
    parser.add_argument("--quiet", action="store_true", help="print nothing on success")
    parser.add_argument("--mujoco", action="store_true",
                        help="also re-run the Fig. 6/7 torque-minimization runs in MuJoCo (1 kHz, torque held) and "
                             "check that their verdicts hold there (about a minute more)")
    parser.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    from ..io import check_output_paths
    from ..paper import reproduce

    from ..paper.settings import PaperSettings

    check_output_paths([("--out", args.out, None)])
    settings = PaperSettings(mujoco_control_rate=1000.0) if args.mujoco else None
    try:
        report = reproduce(args.out, progress=not args.no_progress, settings=settings)
    except KeyboardInterrupt:
        print(f"selfmotion paper: interrupted; {args.out} is unchanged (the files written so far were discarded)",
              file=sys.stderr)
        return 130
    if args.quiet:
        return 0
    print(f"wrote {len(report.files)} files to {report.out_dir} in {report.elapsed:.1f} s")
    stable, unstable = report.stable_point, report.unstable_point
    print(f"  Fig. 6 from {stable.label} and Fig. 7 from {unstable.label} on the x = {stable.target_x:.2f} m curve")
    counts = Counter(claim.verdict for claim in report.claims)
    print("  claims of the paper: " + ", ".join(f"{count} {verdict}" for verdict, count in sorted(counts.items())))
    for claim in report.claims:
        if claim.verdict != "supported":
            print(f"  {claim.figure} {claim.verdict}: {claim.statement}")
    print(f"  see {report.out_dir / 'report.md'}")
    return 0
