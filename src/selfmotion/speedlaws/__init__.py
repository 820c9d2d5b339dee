"""Speed laws along a self-motion curve: how the speed of a self-motion changes with arc length.

* :mod:`~selfmotion.speedlaws.torque_minimization`: torque minimization's law ``ds/dsigma = -k s``
  (``lap_speed_factors``, ``reduce_or_wait``);
* :mod:`~selfmotion.speedlaws.controller_law`: any controller's law ``ds/dt = a0 + a1 s + a2 s^2``
  (``speed_law_coefficients``, ``predict_speed``).

Nothing is imported here (each module is imported by its full path).
"""
