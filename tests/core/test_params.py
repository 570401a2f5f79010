from __future__ import annotations

import json

import pytest
from hypothesis import given
from hypothesis import strategies as st

from usd_text2mat.core.errors import InputError, ParameterRangeError
from usd_text2mat.core.params import (
    LEARNED_FIELDS,
    LOBE_FIELDS,
    PARAM_FIELDS,
    SEE_THROUGH_ROUGHNESS,
    MaterialParams,
    MaterialPrediction,
)

unit = st.floats(0.0, 1.0, allow_nan=False)


def test_defaults_are_valid_and_have_eleven_fields_plus_lobes() -> None:
    p = MaterialParams()
    assert set(p.to_dict()) == set(PARAM_FIELDS) | set(LOBE_FIELDS)
    assert len(PARAM_FIELDS) == 11 and len(LEARNED_FIELDS) == 8
    assert p.lobes() == {}  # the defaults change nothing: a look without lobes is the paper's look


def test_paper_json_without_lobes_still_loads() -> None:
    d = {k: v for k, v in MaterialParams(base_color=(0.2, 0.4, 0.1)).to_dict().items() if k in PARAM_FIELDS}
    p = MaterialParams.from_dict(d)
    assert p.resolved_transmission_color == (0.2, 0.4, 0.1)  # tints follow the base colour unless given
    assert p.resolved_subsurface_color == p.resolved_fuzz_color == (0.2, 0.4, 0.1)


@pytest.mark.parametrize(
    ("field", "value", "lo", "hi"),
    [
        ("coat_ior", 0.9, 1.0, 3.0),
        ("thin_film_thickness", 7.0, 0.0, 5.0),
        ("emission_luminance", -1.0, 0.0, 1e9),
        ("subsurface_radius", 2.0, 0.0, 1.0),
        ("thin_film_weight", 1.5, 0.0, 1.0),
    ],
)
def test_lobe_ranges(field: str, value: float, lo: float, hi: float) -> None:
    with pytest.raises(ParameterRangeError) as e:
        MaterialParams(**{field: value})
    assert e.value.field == field and f"[{lo}, {hi}]" in str(e.value)


def test_lobe_colours_checked_and_round_trip() -> None:
    with pytest.raises(ParameterRangeError, match=r"transmission_color\[0\]"):
        MaterialParams(transmission_color=(1.5, 0.2, 0.1))
    with pytest.raises(InputError, match="geometry_thin_walled"):
        MaterialParams(geometry_thin_walled=1)  # type: ignore[arg-type]
    p = MaterialParams(transmission_color=(0.8, 0.5, 0.1), emission_luminance=250.0, geometry_thin_walled=True)
    assert MaterialParams.from_dict(json.loads(json.dumps(p.to_dict()))) == p
    assert p.lobes() == {"transmission_color": [0.8, 0.5, 0.1], "emission_luminance": 250.0,
                         "geometry_thin_walled": True}  # fmt: skip
    assert p.with_(coat_ior=9.0).coat_ior == 3.0  # computed values clamp to the field's range


@pytest.mark.parametrize(
    ("field", "value", "lo", "hi"),
    [
        ("specular_roughness", 1.5, 0.0, 1.0),
        ("base_metalness", -0.1, 0.0, 1.0),
        ("specular_ior", 3.2, 1.0, 3.0),
        ("specular_ior", 0.5, 1.0, 3.0),
        ("transmission_weight", float("nan"), 0.0, 1.0),
    ],
)
def test_out_of_range_names_field_value_and_range(field: str, value: float, lo: float, hi: float) -> None:
    with pytest.raises(ParameterRangeError) as e:
        MaterialParams(**{field: value})
    msg = str(e.value)
    assert field in msg and f"[{lo}, {hi}]" in msg and e.value.field == field


def test_base_color_component_checked() -> None:
    with pytest.raises(ParameterRangeError, match=r"base_color\[1\]"):
        MaterialParams(base_color=(0.5, 1.2, 0.1))


def test_clamped_and_with() -> None:
    p = MaterialParams.clamped(specular_roughness=2.0, specular_ior=9.0, base_color=(-1, 0.5, 3))
    assert p.specular_roughness == 1.0 and p.specular_ior == 3.0 and p.base_color == (0.0, 0.5, 1.0)
    assert p.with_(base_metalness=0.7).base_metalness == 0.7


def test_from_dict_rejects_unknown_and_missing_keys() -> None:
    d = MaterialParams().to_dict()
    d["bogus"] = 1
    del d["coat_weight"]
    with pytest.raises(InputError, match="unknown keys \\['bogus'\\], missing keys \\['coat_weight'\\]"):
        MaterialParams.from_dict(d)


@given(
    st.fixed_dictionaries({f: unit for f in LEARNED_FIELDS + ("transmission_weight",)}),
    st.tuples(unit, unit, unit),
    st.floats(1.0, 3.0),
    st.text(max_size=40),
)
def test_json_round_trip(values: dict[str, float], color: tuple[float, float, float], ior: float, prompt: str) -> None:
    p = MaterialParams(base_color=color, specular_ior=ior, **values)
    pred = MaterialPrediction(prompt=prompt, name="Look", params=p, source="test")
    back = MaterialPrediction.from_json_dict(json.loads(pred.to_json()))
    assert back == pred
    assert set(json.loads(pred.to_json())) == {"prompt", "name", "params", "source"}


@given(st.floats(allow_nan=True, allow_infinity=True))
def test_any_float_either_valid_or_range_error(x: float) -> None:
    try:
        p = MaterialParams(coat_weight=x)
    except ParameterRangeError:
        assert not (0.0 <= x <= 1.0)
    else:
        assert 0.0 <= p.coat_weight <= 1.0


def test_see_through_is_clear_and_smoother_than_frosted() -> None:
    glass = MaterialParams(transmission_weight=1.0, specular_roughness=0.0)
    assert glass.is_see_through
    assert not glass.with_(specular_roughness=SEE_THROUGH_ROUGHNESS).is_see_through and glass.is_clear
    assert not glass.with_(base_metalness=1.0).is_see_through
