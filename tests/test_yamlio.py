"""The loader: clear errors, safe parsing, and no unhandled exception for any input."""
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wmrctl.experiments.compare import CompareConfig
from wmrctl.scenario import loader as yamlio
from wmrctl.scenario.schema import Scenario
from wmrctl.scenario.sweep import SweepConfig


def _load_text(text, model=Scenario):
    return yamlio.validate(yamlio.parse(text), model)


def test_lines_and_columns_of_invalid_yaml():
    with pytest.raises(yamlio.ConfigError) as e:
        yamlio.parse("a: 1\nb: [1, 2\nc: 3\n")
    assert "invalid YAML" in e.value.lines[0] and ":3:" in e.value.lines[0]


def test_nested_field_path_and_line():
    text = "name: x\ndisturbances:\n  - type: friction\n  - type: step\n    amplitude: abc\n"
    with pytest.raises(yamlio.ConfigError) as e:
        _load_text(text)
    assert e.value.lines == ["<input>:5: disturbances[1].amplitude: Input should be a valid number (got 'abc')"]


def test_safe_loader_refuses_python_tags():
    with pytest.raises(yamlio.ConfigError, match="tag refused"):
        yamlio.parse("x: !!python/object/apply:os.system ['true']\n")


def test_set_dotted_reads_values_as_yaml_not_code():
    data = {}
    yamlio.set_dotted(data, "controller.k1=__import__('os')")
    assert data == {"controller": {"k1": "__import__('os')"}}
    with pytest.raises(yamlio.ConfigError):
        yamlio.set_dotted(data, "controller.k1=.inf")


scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=8))
documents = st.recursive(scalars, lambda kids: st.one_of(
    st.lists(kids, max_size=4), st.dictionaries(st.text(max_size=8), kids, max_size=4)), max_leaves=12)

FIELDS = ["name", "plant.M", "plant.preset", "plant.k_scale", "controller.type", "controller.k1",
          "controller.rbf.nodes", "controller.observer.c2", "simulation.dt", "simulation.duration",
          "output.sample_interval", "references.phi.type", "references.v", "disturbances", "metrics.steady_state_start"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(doc=documents)
def test_arbitrary_documents_never_crash_the_loader(doc):
    text = yaml.safe_dump(doc)
    for model in (Scenario, CompareConfig, SweepConfig):
        try:
            _load_text(text, model)
        except yamlio.ConfigError as exc:
            assert exc.lines and all(isinstance(x, str) and x for x in exc.lines)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(FIELDS), value=documents)
def test_arbitrary_field_values_never_crash_the_loader(field, value):
    data = {}
    yamlio.set_path(data, field, value)
    try:
        sc = _load_text(yaml.safe_dump(data))
    except yamlio.ConfigError as exc:
        assert exc.lines
    else:
        assert sc.simulation.dt > 0 and math.isfinite(sc.simulation.dt)


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200))
def test_arbitrary_text_never_crashes_the_parser(text):
    try:
        yamlio.parse(text)
    except yamlio.ConfigError as exc:
        assert exc.lines


@pytest.mark.parametrize("text,value", [
    ("1e-3", 0.001), ("2e5", 200000.0), ("1.5e8", 1.5e8), ("-4E2", -400.0), (".5e1", 5.0),
    ("1.0e+2", 100.0), ("0.001", 0.001), ("20", 20),
])
def test_numbers_in_exponent_form_are_numbers(text, value):
    """PyYAML (YAML 1.1) takes 1e-3 for a string; the loader reads it as YAML 1.2 does."""
    got = yamlio.parse(f"x: {text}\n").data["x"]
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text", ["'1e-3'", '"20"', "e5", "1e", "1.2.3e4", "0x1p3"])
def test_quoted_or_malformed_numbers_stay_strings(text):
    assert isinstance(yamlio.parse(f"x: {text}\n").data["x"], str)


def test_a_merge_key_is_not_a_duplicate():
    doc = yamlio.parse("base: &b {k1: 4, k2: 4}\ncontroller:\n  <<: *b\n  k1: 5\n")
    assert doc.data["controller"] == {"k1": 5, "k2": 4}


def test_shared_aliases_within_the_limit_are_read():
    """An anchor used many times is fine while the expanded document stays within the limit."""
    doc = yamlio.parse("a: &a [1, 2, 3]\nb: [*a, *a, *a, *a]\n")
    assert doc.data["b"] == [[1, 2, 3]] * 4


@pytest.mark.parametrize("dt", ["5.0e-324", "1.0e-310", "1.0e-12"])
def test_a_step_count_beyond_any_float_or_the_cap_is_a_config_error(dt):
    """20 s / 5e-324 is inf steps (it crashed the step-count check with OverflowError)."""
    with pytest.raises(yamlio.ConfigError) as e:
        _load_text(f"name: x\nsimulation: {{dt: {dt}}}\n")
    assert any("steps is more than 5e7" in line for line in e.value.lines)
