"""The result contract: every public result has summary() (strict JSON) and table() (a Table with units).

The result types are enumerated from the package (every dataclass exported by ``selfmotion`` and every
dataclass a public function of ``selfmotion`` returns, minus the option and model types that are inputs):
a new result type without the contract fails here until it has one and an example below.
"""

from __future__ import annotations

import csv
import dataclasses
import inspect
import json
import re
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import selfmotion as sm
from selfmotion.errors import InvalidInputError, OutputError
from selfmotion.io import dumps_json
from selfmotion.result_table import Table, series_columns

# Dataclasses of the public API that are inputs (options, settings, models, laws, engines), not results, and
# records of text alone (file paths, a claim's words), which have no numbers to tabulate.
INPUTS = {"TraceOptions", "PaperSettings", "JointLimits", "BuiltinEngine", "MujocoEngine", "AtlasOptions",
          "PlanarArm", "NullspaceLaw", "AtlasFiles", "Claim"}


def _dataclasses_named(annotation, namespace: dict) -> set[type]:
    """The dataclasses an annotation (a string: the modules use postponed annotations) names."""
    found: set[type] = set()
    for name in re.findall(r"[A-Za-z_][A-Za-z_0-9]*", str(annotation)):
        value = namespace.get(name, getattr(sm, name, None) if name in sm.__all__ else None)
        if isinstance(value, type) and dataclasses.is_dataclass(value):
            found.add(value)
    return found


def public_result_types() -> set[type]:
    found: set[type] = set()
    for name in sm.__all__:
        value = getattr(sm, name)
        if isinstance(value, type) and dataclasses.is_dataclass(value):
            found.add(value)
        elif inspect.isfunction(value):
            found |= _dataclasses_named(inspect.signature(value).return_annotation, vars(inspect.getmodule(value)))
    found = {kind for kind in found if kind.__name__ not in INPUTS}
    pending = list(found)
    while pending:  # the result records nested in a result are results too
        kind = pending.pop()
        namespace = vars(inspect.getmodule(kind))
        for item in dataclasses.fields(kind):
            for nested in _dataclasses_named(item.type, namespace):
                if nested.__name__ not in INPUTS and nested not in found:
                    found.add(nested)
                    pending.append(nested)
    return found


@pytest.fixture(scope="module")
def examples():
    """One instance of every result type, from small cheap runs (or built by hand where a run is long)."""
    from selfmotion.atlases.results import AtlasOptions, TargetResult
    from selfmotion.bench.results import BenchResult
    from selfmotion.curves.curve import SingularPoint
    from selfmotion.speedlaws.controller_law import predict_speed
    from selfmotion.nullspace import nullspace_gains, nullspace_mode
    from selfmotion.nullspace.results import FreeMode
    from selfmotion.paper.results import ChosenPoint, Claim, SimulationOutcome
    from selfmotion.robots.planar import uniform_planar_arm
    from selfmotion.simulation.speed_law import run_speed_law_prediction
    from selfmotion.speedlaws.torque_minimization import speed_profile

    arm = sm.load("planar3")
    limited = arm.with_limits(effort=[30.0, 20.0, 10.0], velocity=[2.0, 2.0, 2.0])
    curve = sm.trace(arm, target=[2.0, 0.0])
    q = curve.q[5]
    kin = sm.kinetics(limited, q)
    batch = sm.kinetics_batch(limited, curve.q[:4])
    run = sm.simulate(arm, q, sm.initial_self_motion(arm, q, 1.0), "torque-min", 0.2, samples=5)
    law = sm.speed_law_coefficients(arm, curve, "torque-min")
    e1, e2 = curve.stable_points[:2]
    fastest = sm.fastest_self_motion(arm, curve, e1.arc_length, e2.arc_length, "+",
                                     torque_limit=np.array([30.0, 20.0, 10.0]), grid_points=60)
    planar4 = uniform_planar_arm(4)
    q4 = np.array([0.3, 0.8, 0.6, 0.4])
    mode = nullspace_mode(arm, sm.trace(arm, np.array([0.3, 1.2, 1.0])), "cartesian-impedance",
                          nullspace_stiffness=5.0)
    advice = nullspace_gains(arm, mode.curve, "cartesian-impedance", settle_time=2.0, damping_ratio=0.7)
    outcome = SimulationOutcome("E", "E1", "+", "torque-min", "completed", None, 1.0, 1.0, 1.0, 0.5, 1.0, 0.0,
                                2.0, 1.0, 2.0, 0.0, 1.0, None, 1e-9, 0.5)
    point = ChosenPoint("stable", "E1", 2.0, 0.1, q, "rule", {"E1": 1.0}, 1.0, {"+": None, "-": 2.0})
    report = sm.PaperReport(out_dir=Path("out"), files=(), settings=sm.PaperSettings(),
                            curves={}, singular_points={}, stable_point=point, unstable_point=point, runs={},
                            simulations=(outcome,), claims=(Claim("Fig. 6", "s", "supported", "e"),),
                            data={"claims": []})
    row = {"law": "franka-ros", "arm": "panda", "pose": 0, "test": "drift", "predicted": 1.0, "simulated": 1.1,
           "relative_error": 0.1, "met": True, "note": "", "control_rate": 1000.0, "sim_seconds": 0.1,
           "predict_seconds": 0.01, "trace_seconds": 0.05, "seed": 0, "q": "[0]", "selfmotion_version": "x",
           "mujoco_version": "x",
           "pinocchio_version": "x"}
    bench = BenchResult(rows=(row,), laws=("franka-ros",), arms=("panda",), poses=1, seed=0, options={},
                        versions={}, resumed=0, wall_seconds=1.0, engine="mujoco")
    atlas = sm.Atlas(arm_name="planar3", task_kind="planar", targets=np.array([[2.0, 0.0], [9.0, 0.0]]),
                     results=(TargetResult(0, "ok", "", curves=1, length=5.0), TargetResult(1, "unreachable", "far")),
                     options=AtlasOptions(), fingerprint="f")
    best = sm.most_unstable_direction(planar4, q4)
    items = [kin, kin.max_speed, batch, batch.max_speed, curve, curve.self_check, run, law,
             predict_speed(law, 0.0, 1.0, 0.5, samples=5), run_speed_law_prediction(run), fastest, fastest.baselines,
             sm.directional_kinetics(planar4, q4, [1.0, 0.0]), best, sm.growth_rate_form(planar4, q4),
             sm.reduce_or_wait(curve, float(curve.arc_length[3]), "+"), speed_profile(curve, 0.0, 1.0, "+", 1.0, 5),
             mode, mode.modes[0], mode.equilibria[0], mode.modes[0].margin_plus, mode.start_sampled,
             mode.joint_dynamics, mode.along, advice, bench, atlas, atlas.results[0], report, outcome, point,
             curve.stable_points[0], curve.curvature_extrema[0], SingularPoint(0.5, q, 0.0),
             FreeMode("no null-space term", 1.2, 0.0, np.inf, np.full(3, np.inf))]
    by_type: dict[type, list] = {}
    for item in items:
        by_type.setdefault(type(item), []).append(item)
    return by_type


def test_every_public_result_type_has_an_example(examples):
    missing = {kind.__name__ for kind in public_result_types()} - {kind.__name__ for kind in examples}
    assert not missing, f"add an example of {sorted(missing)} to the fixture (and the contract to the type)"


@pytest.mark.parametrize("kind", sorted(public_result_types(), key=lambda kind: kind.__name__),
                         ids=lambda kind: kind.__name__)
def test_every_result_has_the_summary_and_table_contract(kind, examples, tmp_path):
    for item in examples.get(kind, []):
        summary = item.summary()
        assert isinstance(summary, dict) and all(isinstance(key, str) for key in summary)
        json.loads(dumps_json(summary))  # strict JSON (NaN -> null)
        table = item.table()
        assert isinstance(table, Table)
        assert table.values.ndim == 2 and table.values.shape[1] == len(table.columns) == len(table.units)
        assert all(unit for unit in table.units)
        header, values = table  # the old (header, values) pair
        assert header == list(table.columns) and values is table.values
        path = table.to_csv(tmp_path / f"{kind.__name__}.csv")
        with open(path, newline="") as handle:
            rows = list(csv.reader(handle))
        assert rows[0] == list(table.columns) and len(rows) == len(table) + 1
        np.testing.assert_array_equal(np.array(rows[1:], dtype=float).reshape(table.values.shape), table.values)
        assert json.loads(dumps_json(table.to_dict()))["columns"] == list(table.columns)


def test_the_tables_hold_the_fields_they_name(examples):
    """Columns against the fields they come from (a wrong joint order or a swapped column fails)."""
    (curve,) = examples[sm.SelfMotionCurve]
    table = curve.table()
    np.testing.assert_array_equal(table.column("arc_length"), curve.arc_length)
    np.testing.assert_array_equal(table.column("q2"), curve.q[:, 1])
    np.testing.assert_array_equal(table.column("sustaining_torque_3"), curve.kinetics.sustaining_torque[:, 2])
    assert table.unit("sustaining_torque_3") == "N m at 1 rad/s" and table.unit("q2") == "rad"
    (run,) = examples[sm.SimulationResult]
    table = run.table()
    np.testing.assert_array_equal(table.column("tau2"), run.torque[:, 1])
    np.testing.assert_array_equal(table.column("qd3"), run.qd[:, 2])
    assert table.unit("tau2") == "N m" and table.unit("t") == "s"
    summary = run.summary()
    assert summary["max_speed"] == run.speed.max() and summary["final"]["t"] == run.t[-1]
    kin = examples[sm.Kinetics][0]
    row = kin.table()
    assert len(row) == 1
    np.testing.assert_array_equal(row.column("null_vector_2"), [kin.null_vector[1]])
    assert row.column("slowed_direction")[0] == (1.0 if kin.slowed_direction == "+" else -1.0)
    assert row.column("max_speed_overall")[0] == kin.max_speed.overall
    batch = examples[sm.KineticsBatch][0]
    np.testing.assert_array_equal(batch.table().column("speed_decay_rate"), batch.speed_decay_rate)
    (atlas,) = examples[sm.Atlas]
    table = atlas.table()
    np.testing.assert_array_equal(table.column("ok"), [1.0, 0.0])
    np.testing.assert_array_equal(table.column("x"), [2.0, 9.0])
    assert atlas.table["status"].tolist() == ["ok", "unreachable"]  # the mapping of before


@settings(max_examples=40, deadline=None)
@given(values=arrays(np.float64, st.tuples(st.integers(0, 6), st.integers(1, 4)),
                     elements=st.floats(allow_nan=True, allow_infinity=True)))
def test_a_table_round_trips_through_csv(tmp_path_factory, values):
    columns = tuple(f"c{index}" for index in range(values.shape[1]))
    table = Table(columns, ("1",) * len(columns), values)
    path = table.to_csv(tmp_path_factory.mktemp("csv") / "t.csv")
    with open(path, newline="") as handle:
        rows = list(csv.reader(handle))
    back = np.array(rows[1:], dtype=float).reshape(values.shape)
    np.testing.assert_array_equal(back, values)  # NaN == NaN here; full precision


def test_a_bad_table_is_refused_and_a_failed_write_leaves_no_file(tmp_path):
    with pytest.raises(InvalidInputError, match="one name and one unit per column"):
        Table(("a", "b"), ("1",), np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match="distinct"):
        Table(("a", "a"), ("1", "1"), np.zeros((2, 2)))
    with pytest.raises(InvalidInputError, match="2-D"):
        Table(("a",), ("1",), np.zeros((2, 2, 1)))
    with pytest.raises(InvalidInputError, match="has 3 rows"):
        series_columns([("a", "1", np.zeros(2)), ("b", "1", np.zeros(3))])
    table = Table(("a",), ("m",), np.ones((3, 1)))
    with pytest.raises(OutputError):
        table.to_csv(tmp_path / "missing-folder" / "t.csv")
    assert not (tmp_path / "missing-folder").exists()
    with pytest.raises(InvalidInputError, match="no column 'b'"):
        table.column("b")
