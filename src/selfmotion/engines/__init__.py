"""The engines of :func:`selfmotion.simulation.simulate`: the built-in ODE loop (``engine="builtin"``) and MuJoCo (``engine="mujoco"``)."""
