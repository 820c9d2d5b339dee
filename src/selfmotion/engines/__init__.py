"""Second simulation engines for :func:`selfmotion.simulate` (``engine="mujoco"``)."""
