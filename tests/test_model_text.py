"""The model comparison the generator tests use (tests/model_text.py) tells a model that differs
in the last digit of a float (the same) from one that differs in a number, a name or the
structure (not the same)."""

import pytest
from model_text import RTOL, assert_same_model, model_differences

COMMITTED = """<?xml version="1.0"?>
<robot name="r">
  <!-- leg 1: length 0.9539392014169457 m -->
  <joint name="j1" type="prismatic">
    <origin xyz="0.1 -2.5e-17 0.9539392014169457" rpy="0 0 1.5707963267948966"/>
    <limit lower="-0.4" upper="0.4" effort="1" velocity="1"/>
  </joint>
</robot>
"""


def test_the_last_digit_of_a_float_is_the_same_model():
    other = COMMITTED.replace("0.9539392014169457", "0.9539392014169458").replace("-2.5e-17", "3e-17")
    assert other != COMMITTED
    assert model_differences(COMMITTED, other) == []
    assert model_differences(COMMITTED.encode(), other) == []  # bytes and str alike


def test_layout_whitespace_between_elements_is_not_a_difference():
    assert model_differences(COMMITTED, COMMITTED.replace("\n  <joint", "<joint")) == []


@pytest.mark.parametrize(
    "old, new",
    [
        ("0.9539392014169457\" rpy", f"{0.9539392014169457 * (1 + 100 * RTOL)!r}\" rpy"),  # a number beyond RTOL
        ('name="j1"', 'name="j2"'),  # a name
        ('type="prismatic"', 'type="revolute"'),  # a word
        ('upper="0.4" ', ""),  # an attribute gone
        ("length 0.9539392014169457 m", "length 0.96 m"),  # a number in a comment
        ("0.1 -2.5e-17", "0.1 -2.5e-17 0"),  # a token more
        ("<joint name", "<link name=\"extra\"/><joint name"),  # an element more
    ],
)
def test_a_real_change_is_reported(old, new):
    changed = COMMITTED.replace(old, new, 1)
    assert changed != COMMITTED
    assert model_differences(COMMITTED, changed)
    with pytest.raises(AssertionError):
        assert_same_model(COMMITTED, changed)


def test_round_off_beside_a_matrix_s_large_entries_is_zero_but_not_beside_small_ones():
    big = '<robot name="r"><spring matrix="4.2e7 0 0 -2.9e-12"/></robot>'
    assert model_differences(big, big.replace("-2.9e-12", "0")) == []
    small = '<robot name="r"><spring matrix="1e-3 0 0 -2.9e-12"/></robot>'
    assert model_differences(small, small.replace("-2.9e-12", "3e-12"))
