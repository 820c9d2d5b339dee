import numpy as np
import pytest

from selfmotion.errors import (
    InvalidInputError, RedundancyError, SingularConfigurationError, redundancy_error, require_redundancy,
    singular_configuration_error,
)
from selfmotion.robots.planar import paper_arm, uniform_planar_arm
from selfmotion.validation import as_positive, as_vector


def test_as_vector_accepts_lists_and_batches():
    np.testing.assert_array_equal(as_vector([1, 2, 3], 3, "q"), [1.0, 2.0, 3.0])
    assert as_vector(np.zeros((4, 3)), 3, "q", batch=True).shape == (4, 3)


@pytest.mark.parametrize("value, message", [
    ([1, 2], "give exactly 3 values"),
    (np.zeros((2, 3)), "shape"),
    ([1, np.nan, 3], "NaN"),
    ([1, np.inf, 3], "infinite"),
    (["a", "b", "c"], "numeric"),
])
def test_as_vector_rejects_bad_input_clearly(value, message):
    with pytest.raises(InvalidInputError, match=message):
        as_vector(value, 3, "q")


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_as_positive_rejects(value):
    with pytest.raises(InvalidInputError, match="positive"):
        as_positive(value, "duration")


def test_require_redundancy_returns_r_or_raises_one_line():
    assert require_redundancy(paper_arm(), 1, "kinetics()") == 1
    assert require_redundancy(uniform_planar_arm(5), 1, "self-motion", at_least=True) == 3
    with pytest.raises(RedundancyError) as info:
        require_redundancy(uniform_planar_arm(4), 1, "tracing", hint="use directional_kinetics")
    message = str(info.value)
    assert message == ("planar4 has n=4 joints and a task of dimension m=2 (redundancy r = n - m = 2); "
                       "tracing needs r = 1: use directional_kinetics")
    with pytest.raises(RedundancyError, match=r"r = n - m = 0\); self-motion needs r >= 1"):
        require_redundancy(uniform_planar_arm(2), 1, "self-motion", at_least=True)
    assert "\n" not in str(redundancy_error("this task", 4, 3, 1, "x"))


def test_singular_configuration_error_names_the_place_and_never_a_full_rank():
    error = singular_configuration_error("planar3", [0.0, 1e-9, 0.5], 3e-11, 1e-9, rank=2, task_dimension=2,
                                         batch_index=4, what="no direction")
    assert isinstance(error, SingularConfigurationError) and error.rank == 1
    assert str(error) == ("the task Jacobian of planar3 at batch index 4 at q = [0.0, 0.0, 0.5] is singular "
                          "(singularity measure 3e-11 <= 1e-09, rank 1 < 2): no direction; "
                          "move the arm away from the singular configuration")
    bare = singular_configuration_error(None, None, 0.0, 1e-9)
    assert str(bare).startswith("the task Jacobian is singular (singularity measure 0 <= 1e-09)") and bare.rank is None


def test_as_configuration_refuses_joint_values_beyond_float_precision():
    from selfmotion.validation import MAX_JOINT_VALUE, as_configuration

    np.testing.assert_array_equal(as_configuration([MAX_JOINT_VALUE, -1.0], 2), [MAX_JOINT_VALUE, -1.0])
    for value in (1e308, -2 * MAX_JOINT_VALUE):
        with pytest.raises(InvalidInputError, match="modulo 2 pi"):
            as_configuration([0.0, value], 2, "q")
    with pytest.raises(InvalidInputError, match="NaN"):
        as_configuration([0.0, np.nan], 2)


def test_as_arm_says_what_to_pass():
    from selfmotion.robots.planar import paper_arm
    from selfmotion.validation import as_arm

    as_arm(paper_arm(), "kinetics")
    with pytest.raises(InvalidInputError, match=r"kinetics needs an arm model, got 'planar3': pass sm.load\('planar3'\)"):
        as_arm("planar3", "kinetics")
    with pytest.raises(InvalidInputError, match="got int"):
        as_arm(3, "kinetics")


def test_check_memory_refuses_more_than_is_available(monkeypatch):
    from selfmotion import validation

    monkeypatch.setattr(validation, "available_memory", lambda: 2_000_000_000)
    validation.check_memory(1e9, "a grid", "choose a smaller grid")
    with pytest.raises(InvalidInputError, match=r"a grid would need about 3 GB, more than the 2 GB .*choose a smaller"):
        validation.check_memory(3e9, "a grid", "choose a smaller grid")
    monkeypatch.setattr(validation, "available_memory", lambda: None)  # unknown: no refusal
    validation.check_memory(1e30, "a grid", "choose a smaller grid")
    assert validation.available_memory is not None
