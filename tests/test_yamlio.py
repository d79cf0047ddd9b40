"""The loader: clear errors, safe parsing, and no unhandled exception for any input."""
import math

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wmrctl.scenario.compare import CompareConfig
from wmrctl.scenario import loader, overrides
from wmrctl.scenario.document import ConfigError
from wmrctl.scenario.schema import CONTROLLER_MODELS, Scenario
from wmrctl.scenario.sweep import SweepConfig


def _load_text(text, model=Scenario):
    return loader.validate(loader.parse(text), model)


def test_lines_and_columns_of_invalid_yaml():
    with pytest.raises(ConfigError) as e:
        loader.parse("a: 1\nb: [1, 2\nc: 3\n")
    assert "invalid YAML" in e.value.lines[0] and ":3:" in e.value.lines[0]


def test_nested_field_path_and_line():
    text = "name: x\ndisturbances:\n  - type: friction\n  - type: step\n    amplitude: abc\n"
    with pytest.raises(ConfigError) as e:
        _load_text(text)
    assert e.value.lines == ["<input>:5: disturbances[1].amplitude: Input should be a valid number (got 'abc')"]


def test_safe_loader_refuses_python_tags():
    with pytest.raises(ConfigError, match="tag refused"):
        loader.parse("x: !!python/object/apply:os.system ['true']\n")


def test_set_dotted_reads_values_as_yaml_not_code():
    data = {}
    overrides.set_dotted(data, "controller.k1=__import__('os')")
    assert data == {"controller": {"k1": "__import__('os')"}}
    with pytest.raises(ConfigError):
        overrides.set_dotted(data, "controller.k1=.inf")


scalars = st.one_of(st.none(), st.booleans(), st.integers(), st.floats(allow_nan=True, allow_infinity=True),
                    st.text(max_size=8))
documents = st.recursive(scalars, lambda kids: st.one_of(
    st.lists(kids, max_size=4), st.dictionaries(st.text(max_size=8), kids, max_size=4)), max_leaves=12)

FIELDS = ["name", "plant.M", "plant.preset", "plant.k_scale", "controller.type", "controller.k1",
          "controller.rbf.nodes", "controller.observer.c2", "simulation.dt", "simulation.duration",
          "output.sample_interval", "references.phi.type", "references.v", "disturbances", "metrics.steady_state_start"]


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(doc=documents)
@pytest.mark.slow
def test_arbitrary_documents_never_crash_the_loader(doc):
    text = yaml.safe_dump(doc)
    for model in (Scenario, CompareConfig, SweepConfig):
        try:
            _load_text(text, model)
        except ConfigError as exc:
            assert exc.lines and all(isinstance(x, str) and x for x in exc.lines)


@settings(max_examples=300, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(field=st.sampled_from(FIELDS), value=documents)
@pytest.mark.slow
def test_arbitrary_field_values_never_crash_the_loader(field, value):
    data = {}
    overrides.set_path(data, field, value)
    try:
        sc = _load_text(yaml.safe_dump(data))
    except ConfigError as exc:
        assert exc.lines
    else:
        assert sc.simulation.dt > 0 and math.isfinite(sc.simulation.dt)


@settings(max_examples=200, deadline=None)
@given(text=st.text(max_size=200))
def test_arbitrary_text_never_crashes_the_parser(text):
    try:
        loader.parse(text)
    except ConfigError as exc:
        assert exc.lines


@pytest.mark.parametrize("text,value", [
    ("1e-3", 0.001), ("2e5", 200000.0), ("1.5e8", 1.5e8), ("-4E2", -400.0), (".5e1", 5.0),
    ("1.0e+2", 100.0), ("0.001", 0.001), ("20", 20),
])
def test_numbers_in_exponent_form_are_numbers(text, value):
    """PyYAML (YAML 1.1) takes 1e-3 for a string; the loader reads it as YAML 1.2 does."""
    got = loader.parse(f"x: {text}\n").data["x"]
    assert got == value and type(got) is type(value)


@pytest.mark.parametrize("text", ["'1e-3'", '"20"', "e5", "1e", "1.2.3e4", "0x1p3"])
def test_quoted_or_malformed_numbers_stay_strings(text):
    assert isinstance(loader.parse(f"x: {text}\n").data["x"], str)


def test_a_merge_key_is_not_a_duplicate():
    doc = loader.parse("base: &b {k1: 4, k2: 4}\ncontroller:\n  <<: *b\n  k1: 5\n")
    assert doc.data["controller"] == {"k1": 5, "k2": 4}


def test_shared_aliases_within_the_limit_are_read():
    """An anchor used many times is fine while the expanded document stays within the limit."""
    doc = loader.parse("a: &a [1, 2, 3]\nb: [*a, *a, *a, *a]\n")
    assert doc.data["b"] == [[1, 2, 3]] * 4


@pytest.mark.parametrize("dt", ["5.0e-324", "1.0e-310", "1.0e-12"])
def test_a_step_count_beyond_any_float_or_the_cap_is_a_config_error(dt):
    """20 s / 5e-324 is inf steps (it crashed the step-count check with OverflowError)."""
    with pytest.raises(ConfigError) as e:
        _load_text(f"name: x\nsimulation: {{dt: {dt}}}\n")
    assert any("steps is more than 5e7" in line for line in e.value.lines)


# --- precise messages -----------------------------------------------------------------


def _errors(text, model=Scenario):
    with pytest.raises(ConfigError) as e:
        _load_text(text, model)
    return e.value.lines


_SEEN: dict[str, list[str]] = {}


def _errors_once(text):
    """``_errors(text)``, computed once per text for this module: the two walks over the
    whole schema below load the same ~2,900 documents (the loader is a pure function of
    the text; each load is about 10 ms)."""
    if text not in _SEEN:
        _SEEN[text] = _errors(text)
    return list(_SEEN[text])


@pytest.mark.parametrize("ctype", list(CONTROLLER_MODELS))
def test_a_field_of_another_controller_type_is_named_as_such(ctype):
    """Every field that some controller type has and ``ctype`` has not: the message names
    the type and exactly the types that have the field (read from the schema), and never
    suggests the key itself."""
    own = set(CONTROLLER_MODELS[ctype].model_fields)
    foreign = sorted({f for m in CONTROLLER_MODELS.values() for f in m.model_fields} - own)
    assert foreign  # dsc lacks rbf, nndsc the observer, each paper's law the baselines' gains
    for name in foreign:
        owners = [t for t, m in CONTROLLER_MODELS.items() if name in m.model_fields]
        lines = _errors(f"controller:\n  type: {ctype}\n  {name}: 1\n")
        verb = "has" if len(owners) == 1 else "have"
        assert lines == [f"<input>:3: controller.{name}: not a field of the {ctype} controller; {', '.join(owners)} {verb} it "
                         "(choose one of them as type, or remove the key)"], (ctype, name)


def _choices(tp):
    """The models a value of annotation ``tp`` can be (a union's members)."""
    import typing

    from pydantic import BaseModel

    if isinstance(tp, type) and issubclass(tp, BaseModel):
        return [tp]
    if typing.get_origin(tp) not in (typing.Union, typing.Annotated):
        return []
    args = typing.get_args(tp)
    return [m for a in (args[:1] if typing.get_origin(tp) is typing.Annotated else args) for m in _choices(a)]


def _tag(model):
    f = model.model_fields.get("type")
    return f.default if f is not None and isinstance(f.default, str) else None


def _sections(model, prefix=(), tags=()):
    """(path, model, tags) of every section of the schema reached through model fields
    (not list items); ``tags`` are the ``type`` values the path needs on the way."""
    yield prefix, model, tags
    for name, f in model.model_fields.items():
        for sub in _choices(f.annotation):
            tag = _tag(sub)
            yield from _sections(sub, prefix + (name,), tags + (((prefix + (name, "type")), tag),) if tag else tags)


@pytest.mark.slow
def test_unknown_keys_are_never_suggested_as_themselves():
    """Any field name of the whole schema put in a section that does not have it: the
    suggestion (if any) is a field of that section, and never the key itself."""
    every = sorted({n for _, m, _ in _sections(Scenario) for n in m.model_fields})
    checked = 0
    for loc, model, tags in _sections(Scenario):
        for name in every:
            if not loc or name in model.model_fields:
                continue  # the top level holds sections
            data: dict = {}
            for path, tag in tags:
                overrides.set_path(data, ".".join(path), tag)
            overrides.set_path(data, ".".join(loc + (name,)), 1)
            lines = _errors_once(yaml.safe_dump(data))
            mine = [ln for ln in lines if f" {'.'.join(loc)}.{name}:" in ln]
            assert mine, (loc, name, lines)
            for ln in mine:
                checked += 1
                assert f"did you mean '{name}'" not in ln, ln
                guess = ln.partition("did you mean '")[2].partition("'")[0]
                assert not guess or guess in model.model_fields, ln
    assert checked > 500


@pytest.mark.parametrize("text,expected", [
    # a controller field, not one of plant: where it lives, never a plant field for it
    ("plant: {tau: 3}\n", "<input>:1: plant.tau: not a field of plant; it is a field of controller: controller.tau "
     "(type dsc or dsc-obs or nndsc or nndsc-obs)"),
    # where it lives, and the plant's own k (a typo is as likely)
    ("plant: {k1: 3}\n", "<input>:1: plant.k1: not a field of plant; it is a field of controller: controller.k1 "
     "(type dsc or dsc-obs or nndsc or nndsc-obs or backstepping) (or did you mean 'k'?)"),
    ("controller: {type: dsc, kk1: 3}\n", "<input>:1: controller.kk1: unknown key; did you mean 'k1'?"),
    ("simulation: {dtt: 0.1}\n", "<input>:1: simulation.dtt: unknown key; did you mean 'dt'?"),
    # a numbered key one past the section's last: too short for a close match, so its kin are named
    ("controller: {type: nndsc, m4: 0.1}\n", "<input>:1: controller.m4: unknown key; the section has m1, m2, m3"),
    ("controller: {type: dsc, k4: 3}\n", "<input>:1: controller.k4: unknown key; the section has k1, k2, k3"),
    ("controller: {type: dsc, x4: 3}\n", "<input>:1: controller.x4: unknown key"),
])
def test_unknown_key_suggestions_come_from_its_section(text, expected):
    assert _errors(text) == [expected]


@pytest.mark.parametrize("text,expected", [
    # a single value where a section belongs: pydantic said "Input should be a valid dictionary
    # or object to extract fields from", which tells a user of YAML nothing
    ("references: {v: 0.8}\n", "<input>:1: references.v: a section of fields is needed here (key: value lines, or "
     "{key: value, ...}), not a single value; its 'type' is one of 'constant', 'step', 'ramp', 'sine', for example "
     "{type: constant, value: 0.8} (got 0.8)"),
    ("controller: nndsc\n", "<input>:1: controller: a section of fields is needed here (key: value lines, or "
     "{key: value, ...}), not a single value; its 'type' is one of 'dsc', 'dsc-obs', 'nndsc', 'nndsc-obs', 'pid', "
     "'smc', 'backstepping', for example {type: nndsc} (got 'nndsc')"),
    ("plant: 3\n", "<input>:1: plant: a section of fields is needed here (key: value lines, or {key: value, ...}), "
     "not a single value (got 3)"),
    ("controller: {type: nndsc, rbf: 5}\n", "<input>:1: controller.rbf: a section of fields is needed here (key: value "
     "lines, or {key: value, ...}), not a single value (got 5)"),
    ("disturbances: friction\n", "<input>:1: disturbances: a list is needed here (lines starting with '- ', or "
     "[a, b, ...]); for example [{type: friction, Fc: 1.5, B: 0.8}] (got 'friction')"),
])
def test_a_single_value_where_a_section_or_list_belongs_says_what_to_write(text, expected):
    assert _errors(text) == [expected]


def test_a_field_of_another_section_is_named_where_it_lives():
    """Any field name of the schema put in a section that does not have it, where another
    section (found here by walking the schema's sections, independently of the message
    code) has it: the message names that section's path of it."""
    homes: dict[str, set[str]] = {}
    for loc, model, _ in _sections(Scenario):
        for n in model.model_fields:
            homes.setdefault(n, set()).add(".".join(loc + (n,)))
    checked = 0
    for loc, model, tags in _sections(Scenario):
        for name, where in sorted(homes.items()):
            if name in model.model_fields or name == "type":
                continue
            data: dict = {}
            for path, tag in tags:
                overrides.set_path(data, ".".join(path), tag)
            overrides.set_path(data, ".".join(loc + (name,)), 1)
            mine = [ln for ln in _errors_once(yaml.safe_dump(data)) if f" {'.'.join(loc + (name,))}:" in ln]
            assert mine, (loc, name)
            said = mine[0].partition(": ")[2]
            if "it (choose one of them as type" in said:
                continue  # a field of another type of this same section: said so
            assert any(f" {w}" in said for w in where), (mine[0], where)
            checked += 1
    assert checked > 500


@pytest.mark.parametrize("data,key,message", [
    ({}, "disturbances.0.Fc", "k: disturbances does not exist, so it has no entry 0; give the whole list (e.g. disturbances=[...])"),
    ({"disturbances": None}, "disturbances.0.Fc", "k: disturbances is null, so it has no entry 0"),
    ({"disturbances": []}, "disturbances.0.Fc", "k: disturbances has 0 entries; index 0 was asked for"),
    ({"disturbances": [{}]}, "disturbances.1.B", "k: disturbances has 1 entry (index 0); index 1 was asked for"),
    ({"disturbances": [{}, {}, {}]}, "disturbances.3", "k: disturbances has 3 entries (indices 0 to 2); index 3 was asked for"),
    ({"disturbances": [{}]}, "disturbances.-2.B", "k: disturbances has 1 entry (index 0); index -2 was asked for"),
    ({"disturbances": [{}]}, "disturbances.Fc", "k: disturbances is a list: give an index, not 'Fc'; disturbances has 1 entry (index 0)"),
    ({"a": {"b": [[1]]}}, "a.b.0.4", "k: a.b.0 has 1 entry (index 0); index 4 was asked for"),
    ({"plant": {"M": 3}}, "plant.M.x", "k: plant.M is a value, not a section"),
])
def test_set_path_says_how_many_entries_a_list_has(data, key, message):
    with pytest.raises(ConfigError) as e:
        overrides.set_path(data, key, 1, origin="k")
    assert message in e.value.lines[0], e.value.lines


def test_set_path_sets_list_items_and_makes_missing_sections():
    data = {"disturbances": [{"type": "friction"}, {"type": "step"}]}
    overrides.set_path(data, "disturbances.1.amplitude", 2.0)
    overrides.set_path(data, "disturbances.-1.start", 1.0)  # Python's counting from the end, as before
    overrides.set_path(data, "plant.motor.km", 0.5)
    assert data == {"disturbances": [{"type": "friction"}, {"type": "step", "amplitude": 2.0, "start": 1.0}],
                    "plant": {"motor": {"km": 0.5}}}


def test_values_through_aliases_are_at_the_line_of_their_use():
    text = ("x-a: &a {k1: 4, rbf: {nodes: 3}}\n"   # 1
            "x-l: &l [1, 2]\n"                      # 2
            "c1: *a\n"                              # 3
            "c2:\n"                                 # 4
            "  <<: *a\n"                            # 5
            "  k1: 7\n"                             # 6
            "items:\n"                              # 7
            "  - *l\n"                              # 8
            "  - 3\n")                              # 9
    doc = loader.parse(text)
    assert doc.lines[("c1",)] == 3 and doc.lines[("c1", "k1")] == 3 and doc.lines[("c1", "rbf", "nodes")] == 3
    assert doc.notes[("c1",)] == "through the alias *a, anchor &a at line 1"
    assert doc.lines[("c2", "k1")] == 6 and ("c2", "k1") not in doc.notes  # the explicit key wins over the merged one
    assert doc.lines[("c2", "rbf")] == 5 and doc.notes[("c2", "rbf")] == "through the alias *a, anchor &a at line 1"
    assert doc.lines[("items", 0)] == 8 and doc.lines[("items", 0, 1)] == 8 and doc.lines[("items", 1)] == 9
    assert doc.lines[("x-a", "k1")] == 1 and not any(k[0] == "x-a" for k in doc.notes)


def test_keys_that_are_not_text_have_their_lines():
    doc = loader.parse("name: a\n1: x\n1.5: z\nnull: w\nc: {2: v}\n")
    assert doc.lines == {("name",): 1, (1,): 2, (1.5,): 3, (None,): 4, ("c",): 5, ("c", 2): 5}
    assert set(doc.data) == {"name", 1, 1.5, None, "c"}
    doc = loader.parse("name: a\ntrue: y\n")  # True == 1 as a key of Python: a document of its own
    assert doc.lines == {("name",): 1, (True,): 2} and list(doc.data)[1] is True


@pytest.mark.parametrize("kind", ["loop", "self", "dangling", "missing", "in-path"])
def test_a_symbolic_link_loop_is_not_a_missing_file(tmp_path, kind):
    from wmrctl.scenario import guards

    p = tmp_path / "a.yaml"
    if kind == "loop":
        p.symlink_to(tmp_path / "b.yaml")
        (tmp_path / "b.yaml").symlink_to(p)
        expected = f"a symbolic link loop ({p} -> {tmp_path / 'b.yaml'} -> {p})"
    elif kind == "self":
        p.symlink_to("a.yaml")
        expected = f"a symbolic link loop ({p} -> a.yaml)"
    elif kind == "dangling":
        p.symlink_to(tmp_path / "gone.yaml")
        expected = "no such file (a dangling symbolic link)"
    elif kind == "missing":
        expected = "no such file"
    else:
        (tmp_path / "d").symlink_to("d")
        p = tmp_path / "d" / "a.yaml"
        expected = "a symbolic link loop in its path"
    assert guards.missing(p) == expected
    with pytest.raises(ConfigError) as e:
        loader.read(p)
    assert e.value.lines == [f"{p}: {expected}"]


@pytest.mark.parametrize("annotation, good, value, words", [
    ("PresetOr[Annotated[float, Field(ge=0, lt=1)], None]", None, 2, "'preset', a number >= 0 and < 1 or null"),
    ("PresetOr[Annotated[int, Field(ge=1, le=10)]]", 10, 0, "'preset' or a whole number from 1 to 10"),
    ("PresetOr[Annotated[int, Field(ge=1, le=10)]]", 1, None, "'preset' or a whole number from 1 to 10"),
])
def test_a_preset_or_number_field_says_in_words_what_it_takes(annotation, good, value, words):
    """The words follow the type and its bounds, in order, null last; one error at the field."""
    from typing import Annotated  # noqa: F401 - in the annotation

    from pydantic import Field, ValidationError, create_model  # noqa: F401

    from wmrctl.scenario.schema import PresetOr, Strict  # noqa: F401

    model = create_model("M", __base__=Strict, x=(eval(annotation), "preset"))  # noqa: S307 - a literal of this test
    assert model(x="preset").x == "preset" and model(x=good).x == good
    with pytest.raises(ValidationError) as e:
        model(x=value)
    assert [(err["loc"], err["msg"]) for err in e.value.errors()] == [(("x",), words)]


def _plain_unions():
    """Every field of the scenario format whose annotation is a union of plain kinds, with
    the data path that reaches it (its section's types set)."""
    import typing

    def plain(tp):
        tp = typing.get_args(tp)[0] if typing.get_origin(tp) is typing.Annotated else tp
        members = [m for m in typing.get_args(tp) if m is not type(None)] if typing.get_origin(tp) is typing.Union else []
        return len(members) > 1 and not any(_choices(m) for m in members)

    for loc, model, tags in _sections(Scenario):
        for name, f in model.model_fields.items():
            if plain(f.annotation):
                yield loc + (name,), tags


UNIONS = sorted(_plain_unions())


def test_the_scenario_has_plain_unions():
    assert {".".join(loc) for loc, _ in UNIONS} >= {"actuator.u_max", "controller.rate_hz", "sensors.encoders.ticks_per_rev"}


@pytest.mark.parametrize("loc,tags", UNIONS, ids=[".".join(loc) for loc, _ in UNIONS])
def test_a_bad_value_of_a_union_field_is_one_line(loc, tags):
    """A value that no member takes (a mapping): one line, at the field, no member labels."""
    data: dict = {}
    for path, tag in tags:
        overrides.set_path(data, ".".join(path), tag)
    overrides.set_path(data, ".".join(loc), {"x": 1})
    mine = [ln for ln in _errors(yaml.safe_dump(data)) if ".".join(loc) in ln]
    assert len(mine) == 1, mine
    assert mine[0].partition(f" {'.'.join(loc)}: ")[2].startswith("'preset'") or " or " in mine[0], mine


@pytest.mark.parametrize("text, message", [
    ("010", "controller.k1: a number is needed, and 010 starts with a 0: YAML 1.1 reads it as octal (8), YAML 1.2 as 10; "
            "write the number without the leading zero (and without quotes)"),
    ("-07", "controller.k1: a number is needed, and -07 starts with a 0: YAML 1.1 reads it as octal (-7), YAML 1.2 as -7"),
    ("09", "controller.k1: a number is needed, and 09 starts with a 0: YAML 1.1 reads it as text, YAML 1.2 as 9"),
    ("1:20", "controller.k1: a number is needed, and 1:20 is a base-60 number in YAML 1.1 (80) and text in YAML 1.2"),
])
def test_a_number_yaml_1_1_and_1_2_read_differently_is_refused_saying_why(runner, tmp_path, text, message):
    """``k1: 010`` was read as 8 (YAML 1.1's octal; YAML 1.2 and a reader say 10), and the
    run went ahead with it; now it is text, which the number field refuses, saying why.
    Reliability row 196."""
    from wmrctl.cli import app

    cfg = tmp_path / "c.yaml"
    cfg.write_text(f"controller:\n  type: dsc\n  k1: {text}\nsimulation: {{duration: 1}}\nmetrics: {{steady_state_start: 0.5}}\n")
    res = runner.invoke(app, ["simulate", str(cfg), "-o", str(tmp_path / "out"), "--no-plots"])
    assert res.exit_code == 2, res.output
    assert f"c.yaml:3: {message}" in res.output.replace("\n", " "), res.output
    assert not (tmp_path / "out").exists() or list((tmp_path / "out").iterdir()) == []


@pytest.mark.parametrize("text, value", [("0", 0), ("-0", 0), ("10", 10), ("0x10", 16), ("0.5", 0.5), ("00.5", 0.5)])
def test_numbers_both_yamls_agree_on_are_still_numbers(text, value):
    got = loader.parse(f"x: {text}\n").data["x"]
    assert got == value and type(got) is type(value)


def test_a_leading_zero_is_kept_as_text_where_text_is_meant():
    assert loader.parse("name: 007\n").data["name"] == "007"       # was the integer 7, refused as a name


@pytest.mark.parametrize("line, message", [
    ("name: 2026-12-13", "name: text is needed, and YAML reads this value as a date (2026-12-13); put it in quotes to mean text"),
    ("name: no", "name: text is needed, and YAML reads this value as a boolean (false: yes, no, on, off, true and false "
                 "are booleans); put it in quotes to mean text"),
    ("description: on", "description: text is needed, and YAML reads this value as a boolean (true:"),
    ("name: 12", "name: text is needed, and YAML reads this value as a number (12); put it in quotes to mean text"),
    ("controller: {type: dsc, k1: 0o17}", "controller.k1: a number is needed, and 0o17 is octal in YAML 1.2 (15) and text "
                                          "in YAML 1.1; write the number in decimal (15)"),
])
def test_a_value_yaml_types_otherwise_than_meant_says_what_it_was_read_as(line, message):
    """Three more of row 196's class (YAML's implicit types): a scenario named by a date
    or ``no``, an octal ``0o17`` (was: ``Input should be a valid string (got
    datetime.date(2026, 12, 13))``, ``(got False)``, ``Input should be a valid number (got
    '0o17')``).  Reliability row 197."""
    with pytest.raises(ConfigError) as info:
        _load_text(line + "\n")
    assert any(m.endswith(message) or message in m for m in info.value.lines), info.value.lines


def test_a_results_folder_given_as_a_config_points_to_its_config(runner, tmp_path):
    """``wmrctl simulate RESULTS_FOLDER`` (or compare --config, sweep, validate) says
    where the config it ran is.  Reliability row 200."""
    from pathlib import Path

    from wmrctl.cli import app

    src = Path(__file__).resolve().parent.parent / "configs" / "paper" / "nominal-dsc.yaml"
    res = runner.invoke(app, ["simulate", str(src), "--set", "simulation.duration=1", "--set",
                              "metrics.steady_state_start=0.5", "--no-plots", "-o", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    folder = next((tmp_path / "r").iterdir())
    for argv in (["simulate", str(folder)], ["compare", "--config", str(folder)], ["validate", str(folder)]):
        res = runner.invoke(app, argv + (["-o", str(tmp_path / "r")] if argv[0] != "validate" else []))
        assert res.exit_code == 2, res.output
        assert f"is a directory, expected a YAML file (a results folder: the config it ran is {folder / 'config.yaml'})" \
            in " ".join(res.output.split()), res.output
    assert len(list((tmp_path / "r").iterdir())) == 1


@pytest.mark.parametrize("text, expected", [
    ("controller: {type: dsc, TAU: 3}\n", "<input>:1: controller.TAU: unknown key; did you mean 'tau'?"),
    ("disturbances:\n  - {type: friction, fc: 1}\n", "<input>:2: disturbances[0].fc: unknown key; did you mean 'Fc'?"),
    ("controller: {type: DSC}\n", "<input>:1: controller.type: unknown type 'DSC'; expected one of 'dsc', 'dsc-obs', 'nndsc', "
                                  "'nndsc-obs', 'pid', 'smc', 'backstepping'; did you mean 'dsc'?"),
    ("controller: {type: NNDSC-Obs}\n", "<input>:1: controller.type: unknown type 'NNDSC-Obs'; expected one of 'dsc', 'dsc-obs', "
                                        "'nndsc', 'nndsc-obs', 'pid', 'smc', 'backstepping'; did you mean 'nndsc-obs'?"),
])
def test_suggestions_ignore_letter_case(text, expected):
    """A key or a type that differs from the schema's in letter case only is suggested as
    the schema writes it (issue 30)."""
    assert _errors(text) == [expected]


def test_a_controller_word_in_capitals_is_suggested_in_lower_case(runner):
    from wmrctl.cli import app

    res = runner.invoke(app, ["compare", "DSC"])
    assert res.exit_code == 2, res.output
    assert "controller 'DSC' is unknown" in res.output and "did you mean 'dsc'?" in res.output, res.output


@pytest.mark.parametrize("given, near", [
    ("example.yml", "configs/example.yaml"),          # another suffix, one folder down
    ("configs/Example.yaml", "configs/example.yaml"),  # letter case
    ("configs/paper/nominal-ds.yaml", "configs/paper/nominal-dsc.yaml"),   # a letter missing
])
def test_a_missing_file_names_a_file_with_a_near_name(tmp_path, monkeypatch, given, near):
    for name in ("configs/example.yaml", "configs/paper/nominal-dsc.yaml", "configs/paper/nominal-nndsc.yaml"):
        (tmp_path / name).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / name).write_text("name: x\n")
    monkeypatch.chdir(tmp_path)
    with pytest.raises(ConfigError) as e:
        loader.read(given)
    assert e.value.lines == [f"{given}: no such file; did you mean {near}?"]


def test_a_missing_file_with_no_near_name_is_only_missing(tmp_path):
    (tmp_path / "other.yaml").write_text("name: x\n")
    with pytest.raises(ConfigError) as e:
        loader.read(tmp_path / "scenario.yaml")
    assert e.value.lines == [f"{tmp_path / 'scenario.yaml'}: no such file"]
