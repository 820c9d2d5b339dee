"""Closed-loop simulation of a redundant arm.

* :mod:`~selfmotion.simulation.run`: :func:`~selfmotion.simulation.run.simulate` and ``initial_self_motion``;
* :mod:`~selfmotion.simulation.result`: :class:`SimulationResult`, the record every engine returns.

Nothing is imported here (each module is imported by its full path), so that an engine can import the result
without running the simulation module that imports the engines.
"""
