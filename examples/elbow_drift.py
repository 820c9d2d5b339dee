"""Why does my elbow drift? The Panda under Franka's Cartesian impedance controller, in MuJoCo.

The hand is held still by ``cartesian-impedance`` (Franka's example law and gains,
no posture spring); the elbow starts self-moving at 0.1 rad/s. With no null-space
damping it keeps going, with a little it slows, with enough it stops. The speed
law for the controller (three coefficients along the traced self-motion curve,
no time integration of the arm; with the hold term of a 1 kHz loop) predicts the
speed; MuJoCo runs the controller at 1 kHz with the torque held between updates.

Run: python examples/elbow_drift.py [OUTPUT_DIR]   (writes elbow_drift.png there)
"""

import sys
from pathlib import Path

import numpy as np

import selfmotion as sm

output = Path(sys.argv[1]) if len(sys.argv) > 1 else Path(".")
panda = sm.load("panda")
ready = np.array([0.0, -0.785, 0.0, -2.356, 0.0, 1.571, 0.785])
curve = sm.trace(panda, ready)  # the self-motion curve through the ready pose (the hand's pose held)
speed, duration = 0.1, 3.0
qd0 = sm.initial_self_motion(panda, ready, speed, "+")

from matplotlib.figure import Figure  # noqa: E402

figure = Figure(figsize=(7.0, 4.0), constrained_layout=True)
axis = figure.subplots()
print(f"Panda at the ready pose, elbow at {speed} rad/s, hand held by cartesian-impedance, {duration:g} s in MuJoCo")
for label, damping in (("no null-space damping", 0.0), ("too little (D_n = 0.02)", 0.02),
                       ("enough (D_n = 0.5)", 0.5)):
    options = {"nullspace_damping": damping}
    # control_period: the law of the sampled loop (the held gravity compensation lags by half a period)
    law = sm.speed_law_coefficients(panda, curve, "cartesian-impedance", control_period=1e-3, **options)
    predicted = sm.predict_speed(law, 0.0, speed, duration, samples=61)
    run = sm.simulate(panda, ready, qd0, "cartesian-impedance", duration, engine="mujoco", samples=61,
                      keep_joint_damping=False, **options)
    (line,) = axis.plot(run.t, run.speed, label=f"{label}: MuJoCo")
    axis.plot(predicted.t, np.abs(predicted.speed), "--", color=line.get_color(), label=f"{label}: speed law")
    print(f"  {label:24s} speed after {duration:g} s: MuJoCo {run.speed[-1]:.4g} rad/s, speed law "
          f"{predicted.final_speed:.4g} rad/s; a1 (the damping of the self-motion) {law.plus[1].mean():.3g} 1/s;"
          f" max tip error {run.max_task_error:.1e} m")
axis.set_xlabel("time (s)")
axis.set_ylabel("self-motion speed |qd| (rad/s)")
axis.set_ylim(bottom=0.0)
axis.grid(True, alpha=0.3)
axis.legend(fontsize=8)
figure.savefig(output / "elbow_drift.png", dpi=120)
print(f"wrote {output / 'elbow_drift.png'}")
