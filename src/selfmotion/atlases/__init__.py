"""Workspace atlas: the self-motion kinetics of every target of a workspace grid.

For each tip target the atlas traces every self-motion curve that reaches it
(:func:`selfmotion.curves.tracing.trace_all`) and keeps one row of summary numbers
(:class:`TargetResult`), so that maps over the workspace show where
self-motion is expensive (curvature, sustaining torque, eqs 12-17), where
torque minimization is unstable (E/F points and the sign of ``k``, eqs 19-24)
and how much speed one lap gains (the speed law, ``exp(+-loop integral of k)``).

A target with several disjoint curves gets one row that aggregates them:

* sums: ``curves``, ``samples``, ``length`` (total arc length, rad),
  ``stable_points`` (E), ``unstable_points`` (F), ``singular_points``;
* extremes: ``curvature_min``/``curvature_max`` (|kappa|, 1/rad) and
  ``sustaining_torque_max`` (|t|, N m at 1 rad/s) over every sample of every
  curve; ``lap_factor_plus``/``lap_factor_minus``: the largest per-lap speed
  factor over the closed curves travelled along ``+u``/``-u`` (>1: the speed
  grows every lap); ``max_speed``: the largest self-motion speed (rad/s)
  sustainable along *all* of every curve, ``min`` over the samples of
  ``kinetics.max_speed.overall`` under the arm's limits (NaN without limits,
  0 where somewhere gravity alone exceeds a torque limit);
* arc-length weighted means: ``unstable_fraction_plus``/``_minus``, the
  fraction of the total arc length where travel along ``+u``/``-u`` is
  unstable under torque minimization (``k < 0`` resp. ``k > 0``);
  ``within_limits_fraction``: the fraction of all samples inside the joint
  position limits (curves are traced through the limits, not clipped).

Per-loop quantities of a target with several loops are flattened into
aggregate columns of its one row: ``curves`` (the number of loops),
``length_min``/``length_max`` (the shortest and longest loop, rad),
``within_limits_fraction_min`` (the loop least inside the joint limits),
``max_speed``/``max_speed_median`` (the minimum and the arc-length weighted
median over every loop of the largest constant self-motion speed, rad/s),
``loop_integral_min``/``loop_integral_max`` (over the closed loops, along
``+u``), besides the lap factors and E/F counts above. For one or two loops
these give each loop's value.

Pose targets of URDF arms (:mod:`selfmotion.atlases.poses`): a 3D grid of tip
positions (:func:`workspace_grid`, over given bounds or over the reachable
workspace estimated from random configurations) times a set of tool
orientations (:func:`orientation_set`: ``"down"``, ``"sphere:N"`` or a file of
roll/pitch/yaw rows), combined by :func:`pose_grid`. Each target's loops are
found from ``seeds`` inverse-kinematics starts inside the joint limits; a
solution within ``4 max_step`` rad (modulo 2 pi in revolute joints) of an
already traced loop's samples is on that loop and is not traced again.

``status`` is ``"ok"``, ``"point"`` (the target is on the workspace boundary:
its self-motion is a single singular configuration), ``"unreachable"``,
``"singular"`` (a curve could not be started or followed off a singular
configuration) or ``"error: <ExceptionClass>"``; ``reason`` says why. A
failing target never stops the others.

The work is split into chunks of consecutive targets submitted to a
``concurrent.futures``-style executor: a local
:class:`~concurrent.futures.ProcessPoolExecutor` by default, or a Dask cluster
(``scheduler="tcp://host:port"``, via ``distributed.Client(address).get_executor()``).
Each target's computation is deterministic (fixed inverse-kinematics seeds),
so serial, local-parallel and Dask runs give the same table to the last bit.
With ``out_dir`` every chunk is written whole (atomically) as
``chunks/chunk-NNNNN.npz`` with its targets and a fingerprint of the arm and
options; a later run skips every chunk whose file holds the same targets under
the same fingerprint.

An output folder belongs to one run at a time (:mod:`~selfmotion.atlases.lock`);
its tables carry every setting behind them (:mod:`~selfmotion.atlases.metadata`);
the workers of the local pool end with the run, and a worker that dies is
reported as :class:`WorkerLostError` (:mod:`~selfmotion.atlases.engines`).
"""

from __future__ import annotations

from .engines import WorkerLostError
from .fingerprint import fingerprint
from .lock import FolderInUseError
from .metadata import read_metadata
from .results import (
    CHUNK_DIRECTORY,
    DEFAULT_CHUNK_SIZE,
    FORMAT_VERSION,
    RESULT_COLUMNS,
    Atlas,
    AtlasFiles,
    AtlasOptions,
    TargetResult,
)
from .poses import (
    DOWN_RPY,
    fibonacci_axes,
    orientation_set,
    orientations_from_rpy,
    pose_grid,
    reachable_box,
    tool_axis_orientations,
    workspace_grid,
    workspace_samples,
)
from .run import ChunkCallback, atlas, load_table
from .targets import (
    as_targets,
    grid,
    poses_at,
    position_grid,
    reachable_radii,
    target_coordinates,
    task_kind,
)

__all__ = [
    "Atlas",
    "AtlasFiles",
    "AtlasOptions",
    "CHUNK_DIRECTORY",
    "DOWN_RPY",
    "ChunkCallback",
    "DEFAULT_CHUNK_SIZE",
    "FORMAT_VERSION",
    "FolderInUseError",
    "RESULT_COLUMNS",
    "TargetResult",
    "WorkerLostError",
    "analyze_target",
    "as_targets",
    "atlas",
    "fibonacci_axes",
    "fingerprint",
    "grid",
    "load_table",
    "orientation_set",
    "orientations_from_rpy",
    "pose_grid",
    "poses_at",
    "position_grid",
    "reachable_box",
    "reachable_radii",
    "read_metadata",
    "target_coordinates",
    "task_kind",
    "tool_axis_orientations",
    "workspace_grid",
    "workspace_samples",
]


def __getattr__(name: str) -> object:
    # analyze_target pulls in the curve analysis (SciPy): import it on first use only
    if name == "analyze_target":
        from .analysis import analyze_target

        return analyze_target
    raise AttributeError(f"module 'selfmotion.atlases' has no attribute {name!r}")
