"""YAML 1.2 number spellings: every float form reads as a float, messages tell the truth."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from snamo.errors import ScenarioError
from snamo.importers import load_scenario
from snamo.scenario.yamlpos import load_yaml

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "two_rooms.yaml"
RADIUS = "radius: 0.5"


def digits(min_size: int = 1) -> st.SearchStrategy[str]:
    return st.text("0123456789", min_size=min_size, max_size=4)


@st.composite
def yaml12_float(draw: st.DrawFn) -> str:
    """A YAML 1.2 core-schema float that is not an integer: ``[-+]?(.d+|d+.d*|d+)(e[-+]?d+)?``
    with a dot or an exponent."""
    sign = draw(st.sampled_from(["", "-", "+"]))
    exp = draw(st.sampled_from(["", "e", "E"]))
    if exp:
        exp += draw(st.sampled_from(["", "-", "+"])) + draw(digits())
    forms = [f".{draw(digits())}", f"{draw(digits())}.{draw(digits(0))}"]
    if exp:
        forms.append(draw(digits()))
    return sign + draw(st.sampled_from(forms)) + exp


def scenario_with_radius(tmp_path: Path, spelled: str) -> Path:
    text = EXAMPLE.read_text()
    assert RADIUS in text
    f = tmp_path / "r.yaml"
    f.write_text(text.replace(RADIUS, f"radius: {spelled}"))
    return f


@settings(max_examples=300, derandomize=True, deadline=None)
@given(yaml12_float())
@example("0.5e0")
@example("1e3")
@example("1E3")
@example(".5")
@example("5.")
@example("-0.5e-3")
@example("+1.0")
def test_every_yaml12_float_spelling_reads_as_that_float(spelled: str) -> None:
    data, _, problems = load_yaml(f"v: {spelled}\nq: '{spelled}'\n", "<t>")
    assert problems == []
    assert isinstance(data["v"], float) and data["v"] == float(spelled)
    assert data["q"] == spelled  # quoted: a string


@given(st.from_regex(r"\A[-+]?(0|[1-9][0-9]{0,5})\Z"))
@settings(max_examples=100, derandomize=True, deadline=None)
def test_integers_stay_integers(spelled: str) -> None:
    data, _, _ = load_yaml(f"v: {spelled}\n", "<t>")
    assert type(data["v"]) is int and data["v"] == int(spelled)


@pytest.mark.parametrize(
    ("spelled", "value"),
    [(".inf", math.inf), (".Inf", math.inf), (".INF", math.inf), ("+.inf", math.inf),
     ("-.inf", -math.inf), ("-.Inf", -math.inf), (".nan", math.nan), (".NaN", math.nan),
     (".NAN", math.nan)],
)  # fmt: skip
def test_infinities_and_nan_read_as_floats_and_are_refused_as_not_finite(
    tmp_path: Path, spelled: str, value: float
) -> None:
    data, _, _ = load_yaml(f"v: {spelled}\n", "<t>")
    assert (math.isnan(data["v"]) and math.isnan(value)) or data["v"] == value
    with pytest.raises(ScenarioError) as ei:
        load_scenario(scenario_with_radius(tmp_path, spelled))
    [p] = ei.value.problems
    assert p.path == "robot.radius" and "must be a finite number" in p.message
    assert "remove the quotes" not in p.message


def test_radius_spelled_as_yaml12_floats_is_valid(tmp_path: Path) -> None:
    for spelled in ("0.5e0", "5e-1", "5E-1", ".5", "+0.5", "50e-2"):
        s = load_scenario(scenario_with_radius(tmp_path, spelled))
        assert s.robot.radius == 0.5


@settings(
    max_examples=60,
    derandomize=True,
    deadline=None,
    suppress_health_check=[HealthCheck.function_scoped_fixture],  # the file is rewritten
)
@given(st.one_of(yaml12_float(), st.from_regex(r"\A[0-9][0-9_.:eE+-]{0,7}\Z")))
@example("1_000.5")
@example("1:30.5")
def test_remove_the_quotes_only_when_there_are_quotes(tmp_path: Path, spelled: str) -> None:
    for text, quoted in ((spelled, False), (f'"{spelled}"', True)):
        try:
            load_scenario(scenario_with_radius(tmp_path, text))
        except ScenarioError as e:
            msgs = " ".join(p.message for p in e.problems if p.path == "robot.radius")
            if not quoted:
                assert "remove the quotes" not in msgs, msgs
            elif msgs and "wrong type" in msgs and _python_number(spelled):
                assert "remove the quotes" in msgs, msgs


def _python_number(s: str) -> bool:
    try:
        float(s)
    except ValueError:
        return False
    return True


def test_a_plain_spelling_yaml_does_not_read_says_so(tmp_path: Path) -> None:
    with pytest.raises(ScenarioError) as ei:
        load_scenario(scenario_with_radius(tmp_path, "1_000.5"))
    [p] = ei.value.problems
    assert "YAML does not read this spelling as a number" in p.message
    assert "remove the quotes" not in p.message
