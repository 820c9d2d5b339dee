"""Where in the Panda's workspace is the self-motion kinetically limited?

An atlas of the Franka Panda holding its tool pointing down, over a vertical
slice of the workspace (the x-z plane through the base, y = 0): at every tip
position, every self-motion loop of the pose is traced, and the map shows

(a) the largest constant self-motion speed the arm can hold all along its
    loops under the URDF's joint torque and velocity limits (rad/s; the
    atlas's ``max_speed``, the minimum over every sample of every loop), with
    a marker where torque minimization is unstable enough to matter: some loop
    gains more than ``GAIN_MARK`` of its speed per lap (``lap_factor`` above
    1 + GAIN_MARK, eq 24: the speed is multiplied by ``exp(-loop integral of k)``);
(b) that largest speed gain per lap, percent.

A coarse grid and light tracing settings keep the run short (about 10 s on
one core); ``selfmotion atlas --robot panda`` runs the same analysis on a finer
grid in parallel or on a Dask cluster (docs/atlas-cluster.md).

Run: python examples/panda_atlas.py [FOLDER]   (FOLDER: where to write panda_atlas.png)
"""

import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import selfmotion as sm  # noqa: E402

#: Mark a target where some loop's lap speed factor exceeds 1 + this (5 % faster every lap).
GAIN_MARK = 0.05

panda = sm.load("panda")
xs = np.linspace(0.1, 0.8, 6)
zs = np.linspace(0.0, 0.9, 6)
# Pose targets (T, 4, 4), x fastest: the tool pointing down is R = Rx(pi) = diag(1, -1, -1)
# (as selfmotion.atlases.orientation_set("down"); pose_grid and workspace_grid build such grids too).
targets = np.broadcast_to(np.eye(4), (zs.size * xs.size, 4, 4)).copy()
targets[:, :3, :3] = np.diag([1.0, -1.0, -1.0])
targets[:, 0, 3] = np.tile(xs, zs.size)
targets[:, 2, 3] = np.repeat(zs, xs.size)
result = sm.atlas(panda, targets, executor="serial", progress=False, seeds=6, max_step=0.08, max_turn=0.08)
table = result.table

ok = table["status"] == "ok"
speed = np.where(ok, table["max_speed"], np.nan).reshape(zs.size, xs.size)
gain = np.where(ok, np.fmax(table["lap_factor_plus"], table["lap_factor_minus"]) - 1.0, np.nan)
marked = ok & (gain > GAIN_MARK)
print(f"{panda.name}, tool down, slice y = 0: {len(result)} targets {result.status_counts()}, "
      f"{int(table['curves'][ok].sum())} self-motion loops")
if ok.any():
    slowest, fastest = np.nanargmin(table["max_speed"][ok]), np.nanargmax(table["max_speed"][ok])
    where = np.flatnonzero(ok)
    for label, index in (("most limited", where[slowest]), ("least limited", where[fastest])):
        print(f"  {label}: x = {table['x'][index]:.2f} m, z = {table['z'][index]:.2f} m: "
              f"{table['max_speed'][index]:.3f} rad/s along all of its {table['curves'][index]} loops "
              f"(median {table['max_speed_median'][index]:.3f} rad/s)")
    print(f"  torque minimization gains more than {100 * GAIN_MARK:.0f} % per lap at {int(marked.sum())} of "
          f"{int(ok.sum())} reachable targets (largest gain {100 * np.nanmax(gain):.1f} %)")

figure, axes = plt.subplots(1, 2, figsize=(11.0, 4.8), constrained_layout=True)
edges_x = np.concatenate([[xs[0] - (xs[1] - xs[0]) / 2], (xs[1:] + xs[:-1]) / 2, [xs[-1] + (xs[1] - xs[0]) / 2]])
edges_z = np.concatenate([[zs[0] - (zs[1] - zs[0]) / 2], (zs[1:] + zs[:-1]) / 2, [zs[-1] + (zs[1] - zs[0]) / 2]])
panels = ((speed, "viridis", "largest constant self-motion speed (rad/s)"),
          (100 * gain.reshape(zs.size, xs.size), "magma", "largest speed gain per lap, torque minimization (%)"))
for axis, (values, cmap, label) in zip(axes, panels):
    axis.set_facecolor("0.85")  # grey: unreachable with the tool pointing down
    mesh = axis.pcolormesh(edges_x, edges_z, np.ma.masked_invalid(values), cmap=cmap, shading="flat")
    figure.colorbar(mesh, ax=axis, label=label)
    axis.plot([0.0], [0.0], "ks", markersize=8, label="base")
    axis.set_xlabel("x (m)")
    axis.set_ylabel("z (m)")
    axis.set_aspect("equal")
axes[0].scatter(table["x"][marked], table["z"][marked], marker="^", s=60, facecolor="white", edgecolor="black",
                label=f"> {100 * GAIN_MARK:.0f} % speed gain per lap")
axes[0].legend(loc="upper left", fontsize=8, framealpha=0.9)
axes[0].set_title("(a) where the self-motion is kinetically limited")
axes[1].set_title("(b) how unstable torque minimization is")
figure.suptitle(f"Franka Panda, tool pointing down, workspace slice y = 0 ({len(result)} targets; grey: unreachable)")

folder = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("example-output")
folder.mkdir(parents=True, exist_ok=True)
path = folder / "panda_atlas.png"
figure.savefig(path, dpi=130)
plt.close(figure)
print(f"map written to {path}")
