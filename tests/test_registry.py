"""The model registry: built-in names, and third-party models registered under the entry-point
group ``ocp.models``."""

import sys

import pytest

import ocp
from ocp.core import registry as models


def test_built_in_models_are_listed_with_their_sources():
    names = [m["name"] for m in ocp.available_models()]
    assert {"beaver", "f16", "linear_aero", "f4_climb"} <= set(names)
    assert all(m["source"] for m in ocp.available_models())


def test_a_third_party_model_registers_through_an_entry_point(tmp_path, monkeypatch):
    dist = tmp_path / "ocp_demo_plugin-1.0.dist-info"
    dist.mkdir()
    (dist / "METADATA").write_text("Metadata-Version: 2.1\nName: ocp-demo-plugin\nVersion: 1.0\n")
    (dist / "entry_points.txt").write_text("[ocp.models]\ndemo_body = ocp_demo_plugin:DemoBody\n")
    (tmp_path / "ocp_demo_plugin.py").write_text(
        "from conftest import FreeBody\n\n\nclass DemoBody(FreeBody):\n    name = 'demo_body'\n"
    )
    monkeypatch.syspath_prepend(str(tmp_path))
    models._plugins.cache_clear()
    try:
        assert "demo_body" in models.model_names()
        model = ocp.load_model("demo_body", mass=500.0)
        assert model.parameters["mass"].default == 500.0
        assert model.xdot({"V": 50.0, "h": 100.0}, {})["V"] == pytest.approx(0.0, abs=1e-12)
    finally:
        monkeypatch.undo()
        models._plugins.cache_clear()
        sys.modules.pop("ocp_demo_plugin", None)
    with pytest.raises(ocp.UnknownNameError, match="unknown model 'demo_body'"):
        ocp.load_model("demo_body")


def test_model_options_in_the_name():
    """``name:key=value,...`` reaches every option and parameter, as keywords do in Python."""
    f16 = ocp.load_model("f16:interpolation=bspline,engine=smooth")
    assert (f16.interpolation, f16.engine, f16.moments) == ("bspline", "smooth", "book")
    beaver = ocp.load_model("beaver:layout=quaternion,mass=2400")
    assert beaver.layout == "quaternion" and beaver.parameters["mass"].default == 2400.0
    climb = ocp.load_model("f4_climb:data=bryson,three_d=true")
    assert climb.summary()["data"] == "bryson" and climb.summary()["three_d"] is True
    assert ocp.load_model("linear_aero:b747").summary()["source"].startswith("B. Etkin")
    with pytest.raises(ocp.InputError, match=r"takes no ':fast'.*options: layout"):
        ocp.load_model("beaver:fast")
    with pytest.raises(ocp.InputError, match="'speed' is not key=value"):
        ocp.load_model("f16:engine=smooth,speed")
    with pytest.raises(ocp.InputError, match="sets engine twice"):
        ocp.load_model("f16:engine=smooth,engine=book")
    with pytest.raises(ocp.InputError, match="do not give engine= as well"):
        ocp.load_model("f16:engine=smooth", engine="book")
    with pytest.raises(ocp.UnknownNameError, match="unknown parameter 'foo'"):
        ocp.load_model("beaver:foo=1")


def test_the_card_lists_a_models_options(tmp_path):
    import json
    import subprocess

    done = subprocess.run(
        [sys.executable, "-m", "ocp", "models", "f16:engine=smooth", "--json"],
        cwd=tmp_path, capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    card = json.loads(done.stdout)
    assert card["options"] == {
        "layout": "wind",
        "interpolation": "linear",
        "moments": "book",
        "engine": "smooth",
    }
