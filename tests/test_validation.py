import numpy as np
import pytest

from selfmotion.errors import InvalidInputError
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
