"""Second simulation engines for :func:`selfmotion.simulation.simulate` (``engine="mujoco"``)."""
