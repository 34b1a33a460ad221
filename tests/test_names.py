"""The word "derivatives" meant three things; each now has its own name, and the old names still work with a
DeprecationWarning. The ``name:option`` form of a model name selects its option."""

from __future__ import annotations

import pytest

import ocp
from ocp.core.errors import InputError


def test_the_state_derivative_is_xdot_and_the_old_name_warns(beaver):
    state, controls = {"V": 45.0, "alpha": 0.1, "h": 600.0}, {"elevator": -0.02}
    new = beaver.xdot(state, controls)
    with pytest.warns(DeprecationWarning, match="xdot"):
        old = beaver.derivatives(state, controls)
    assert old == new
    assert set(new) == set(beaver.state_names)


def test_stability_derivatives_have_their_own_name_and_the_old_one_warns(beaver):
    lin = ocp.linearize(beaver, ocp.trim(beaver, 45.0))
    new = lin.stability_derivatives()
    with pytest.warns(DeprecationWarning, match="stability_derivatives"):
        old = lin.derivatives()
    assert old.nondimensional == new.nondimensional


def test_the_stability_derivative_model_is_linear_aero_and_the_old_name_warns():
    names = {m["name"] for m in ocp.available_models()}
    assert "linear_aero" in names and "derivatives" not in names
    with pytest.warns(DeprecationWarning, match="linear_aero"):
        old = ocp.load_model("derivatives", data="b747")
    assert old.name == "linear_aero"


def test_name_option_selects_the_data_set():
    a = ocp.load_model("linear_aero:b747")
    b = ocp.load_model("linear_aero", data="b747")
    assert a.summary() == b.summary()
    assert ocp.load_model("f4_climb:bryson").summary() == ocp.load_model("f4_climb", data="bryson").summary()


@pytest.mark.parametrize(
    ("name", "message"),
    [
        ("beaver:x", "takes no ':x' in its name; give options as 'beaver:key=value"),
        ("linear_aero:", "give the data"),
        (3, "must be a string"),
    ],
)
def test_bad_name_options_are_clear(name, message):
    with pytest.raises(InputError, match=message):
        ocp.load_model(name)


def test_name_option_and_keyword_together_are_refused():
    with pytest.raises(InputError, match="do not give data="):
        ocp.load_model("linear_aero:b747", data="navion")
