"""The shared rename helpers (selfmotion._deprecation): the old name still works and warns, the new one is silent."""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import pytest

from selfmotion._deprecation import renamed_field, renamed_keywords, renamed_method
from selfmotion.errors import InvalidInputError


@renamed_keywords(sigma="arc_length")
def _where(curve: str, arc_length: float = 0.0) -> tuple[str, float]:
    return curve, arc_length


@dataclass(frozen=True)
class _Result:
    duration: float

    time = renamed_field("duration", "time")

    def wrap_arc_length(self, value: float) -> float:
        return value + self.duration

    wrap_arc = renamed_method("wrap_arc_length", "wrap_arc")


def test_an_old_keyword_reaches_the_new_parameter_with_a_warning():
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # the new name and positional calls never warn
        assert _where("c", arc_length=2.0) == ("c", 2.0) == _where("c", 2.0)
    with pytest.warns(DeprecationWarning, match=r"_where\(sigma=\) is deprecated: use arc_length="):
        assert _where("c", sigma=3.0) == ("c", 3.0)


def test_both_names_at_once_is_refused():
    with pytest.raises(InvalidInputError, match="give arc_length= only"):
        _where("c", sigma=1.0, arc_length=2.0)


def test_an_old_field_and_method_name_read_the_new_one_with_a_warning():
    result = _Result(4.0)
    with pytest.warns(DeprecationWarning, match=r"_Result.time is deprecated: use .duration"):
        assert result.time == 4.0
    with pytest.warns(DeprecationWarning, match=r"_Result.wrap_arc is deprecated: use .wrap_arc_length"):
        assert result.wrap_arc(1.0) == 5.0
    with pytest.raises(AttributeError):
        result.time = 1.0  # type: ignore[misc]  # read-only
