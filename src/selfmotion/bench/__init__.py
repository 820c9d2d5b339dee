"""The null-space benchmark (issue 22): published null-space laws side by side on several arms and many
poses, each test simulated in MuJoCo and predicted by the speed law and the null-space mode.

* :mod:`.laws`: the laws, their control rates and the options of each test;
* :mod:`.poses`: seeded poses inside the limits, away from singularities;
* :mod:`.metrics`: the tests of one case (drift, settle, end, coupling, effort, margin, rate);
* :mod:`.run`: :func:`nullspace_bench` on the atlas's executors, resumable;
* :mod:`.results`: the frozen :class:`BenchResult` (the table, its statistics, CSV and Parquet);
* :mod:`.report`: the Markdown summary with the targets, the figures, the HTML page.
"""

from .laws import DEFAULT_LAWS
from .options import BenchOptions, SMOKE_OPTIONS
from .report import write_report
from .results import BenchResult
from .run import DEFAULT_ARMS, nullspace_bench

__all__ = ["DEFAULT_ARMS", "DEFAULT_LAWS", "SMOKE_OPTIONS", "BenchOptions", "BenchResult", "nullspace_bench",
           "write_report"]
