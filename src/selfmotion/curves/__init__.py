"""Self-motion curves (r = 1): tracing one, and the traced curve with its kinetics, landmarks and splines.

* :mod:`~selfmotion.curves.tracing`: :func:`~selfmotion.curves.tracing.trace` / ``trace_all``, the public entry;
* :mod:`~selfmotion.curves.continuation`: the predictor-corrector continuation and :class:`TraceOptions`;
* :mod:`~selfmotion.curves.step`: one continuation step, per arm (compiled in :mod:`~selfmotion.curves.step_kernels`);
* :mod:`~selfmotion.curves.check`: the tracer's self-check at half the step;
* :mod:`~selfmotion.curves.ik`: configurations that reach a target (the curves' starts);
* :mod:`~selfmotion.curves.curve`: :class:`SelfMotionCurve`, the traced curve; its reports in
  :mod:`~selfmotion.curves.summary`;
* :mod:`~selfmotion.curves.arc_splines`, :mod:`~selfmotion.curves.landmarks`: splines over arc length and the
  marked points (A..D, E, F);
* :mod:`~selfmotion.curves.travel`: the direction of travel ``"+"`` / ``"-"``.

Nothing is imported here (each module is imported by its full path), so that importing one module never runs
the others.
"""
