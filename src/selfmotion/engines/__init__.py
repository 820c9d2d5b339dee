"""The engines of :func:`selfmotion.simulation.run.simulate`: the built-in ODE loop (``engine="builtin"``) and MuJoCo (``engine="mujoco"``)."""
