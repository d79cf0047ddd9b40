"""The documentation stays true to the code: the config reference is what the schema
generates, the README stays short, and every relative link (file and #anchor) resolves."""
import re
import subprocess
import sys
import unicodedata
from pathlib import Path

import pytest

from wmrctl.scenario import fieldref

ROOT = Path(__file__).resolve().parent.parent
README_MAX_LINES = 200  # the README is read top to bottom in five minutes
DOCS = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md")), ROOT / "bench" / "README.md"]


def test_config_reference_matches_the_schema():
    page = ROOT / fieldref.PAGE
    assert page.read_text(encoding="utf-8") == fieldref.markdown(), f"stale: run {fieldref.COMMAND}"


def test_config_reference_covers_every_field_of_every_format():
    from wmrctl.scenario import schema as C
    from wmrctl.scenario.compare import CompareConfig
    from wmrctl.scenario.sweep import SweepConfig

    text = (ROOT / fieldref.PAGE).read_text(encoding="utf-8")
    for model in (C.Scenario, C.Plant, C.Simulation, C.NNDSC, C.Observer, C.Friction, CompareConfig, SweepConfig):
        for name in model.model_fields:
            assert f"| `{name}` |" in text, f"{model.__name__}.{name} missing from {fieldref.PAGE}"
    names = list(C.PRESETS)
    for key in C.PRESETS[names[0]]:
        row = next(line for line in text.splitlines() if line.startswith(f"| {key} ("))
        cells = [c.strip() for c in row.strip().strip("|").split("|")][1:]
        assert [float(c) for c in cells] == [C.PRESETS[n][key] for n in names], row

def test_stale_reference_is_detected_and_write_repairs_it(tmp_path, monkeypatch):
    """A changed field description makes the shipped page stale (the test above would
    fail); ``--check`` exits 1 on it and ``--write`` brings it back in step."""
    from wmrctl.scenario.schema import Plant

    page = tmp_path / "config-reference.md"
    page.write_text(fieldref.markdown(), encoding="utf-8")
    assert fieldref.is_current(page)
    monkeypatch.setattr(Plant.model_fields["M"], "description", "Mass, in a changed wording (kg).")
    assert not fieldref.is_current(page)
    assert fieldref.markdown() != (ROOT / fieldref.PAGE).read_text(encoding="utf-8")
    assert fieldref.write(page)
    assert fieldref.is_current(page) and "changed wording" in page.read_text(encoding="utf-8")


@pytest.mark.slow
def test_fieldref_command_line_checks_and_writes(tmp_path):
    page = tmp_path / "ref.md"
    page.write_text("old\n", encoding="utf-8")
    run = lambda *a: subprocess.run([sys.executable, "-m", "wmrctl.scenario.fieldref", *a],
                                    capture_output=True, text=True, cwd=ROOT)
    stale = run("--check", str(page))
    assert stale.returncode == 1 and fieldref.COMMAND in stale.stdout
    assert run("--write", str(page)).returncode == 0
    assert run("--check", str(page)).returncode == 0
    assert page.read_text(encoding="utf-8") == fieldref.markdown()


def test_every_field_is_described():
    from wmrctl.scenario import schema as C

    for model in (C.Scenario, C.Plant, C.Simulation, C.NNDSC, C.DSC, C.Observer, C.Rbf, C.Friction,
                  C.Actuator, C.WheelLimit, C.Sensors, C.Noise, C.Encoders, C.KProjection):
        for name, f in model.model_fields.items():
            if name != "type":
                assert f.description, f"{model.__name__}.{name} has no description"


def test_readme_is_short():
    n = len((ROOT / "README.md").read_text(encoding="utf-8").splitlines())
    assert n < README_MAX_LINES, f"README.md has {n} lines (limit: under {README_MAX_LINES})"


def _slug(heading: str) -> str:
    """GitHub's anchor for a Markdown heading: lower case, punctuation dropped, spaces to '-'."""
    text = re.sub(r"`|\*|_(?=\w)|(?<=\w)_", "", heading.strip()).lower()
    out = []
    for ch in text:
        if ch == " ":
            out.append("-")
        elif ch in "-_" or unicodedata.category(ch)[0] in "LNM":
            out.append(ch)
    return "".join(out)


def _anchors(path: Path) -> set[str]:
    text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)
    return {_slug(m) for m in re.findall(r"^#{1,6} (.+)$", text, flags=re.M)}


def _links(path: Path):
    text = re.sub(r"```.*?```", "", path.read_text(encoding="utf-8"), flags=re.S)
    text = re.sub(r"`[^`\n]*`", "", text)  # code spans are not links
    for target in re.findall(r"\]\(([^)\s]+)\)", text):
        if not re.match(r"[a-z]+:", target):  # http:, https:, mailto: are not checked
            yield target


def _broken(doc: Path) -> list[str]:
    bad = []
    for target in _links(doc):
        file, _, anchor = target.partition("#")
        dest = (doc.parent / file).resolve() if file else doc
        if not dest.exists():
            bad.append(f"{target}: no such file")
        elif anchor and dest.suffix == ".md" and anchor not in _anchors(dest):
            bad.append(f"{target}: no heading with anchor #{anchor} in {dest.name}")
    return bad


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_relative_link_resolves(doc):
    bad = _broken(doc)
    assert not bad, f"{doc.name}: " + "; ".join(bad)


def test_link_checker_sees_a_missing_file_and_a_missing_anchor(tmp_path):
    (tmp_path / "a.md").write_text("# Title\n\n## The paper's numbers\n\n### `sweep file` (SweepConfig)\n",
                                   encoding="utf-8")
    doc = tmp_path / "b.md"
    doc.write_text("[ok](a.md#the-papers-numbers) [ok](a.md#sweep-file-sweepconfig) [gone](missing.md) "
                   "[bad](a.md#nowhere) `[code](x.md)` [web](https://example.org) [self](#nothing)\n",
                   encoding="utf-8")
    assert _broken(doc) == ["missing.md: no such file",
                            "a.md#nowhere: no heading with anchor #nowhere in a.md",
                            "#nothing: no heading with anchor #nothing in b.md"]


# --- what the docs name must exist: options, config fields, modules, counts, defaults ------

# Options the docs name that are not wmrctl's: other programs' (bench scripts, the field
# reference generator), and the deliberately unknown option of a fault case.
FOREIGN_OPTIONS = {
    "--max": "bench/bench_sweep.py",
    "--repeat": "bench/bench_plots.py",
    "--write": "python -m wmrctl.scenario.fieldref",
    "--check": "python -m wmrctl.scenario.fieldref",
    "--bogus": "reliability.md row 59: an unknown option, refused",
}


def _cli_options() -> dict[str, set[str]]:
    """Every option of every wmrctl command, hidden ones included (``--base-set``)."""
    import typer

    from wmrctl.cli import app

    group = typer.main.get_command(app)
    helps = set(group.context_settings.get("help_option_names", ["--help"]))  # click adds them itself
    out = {"": helps | {o for p in group.params for o in (*p.opts, *p.secondary_opts)}}
    for name, cmd in group.commands.items():
        out[name] = helps | {o for p in cmd.params for o in (*p.opts, *p.secondary_opts)}
    return out


def _code_snippets(text: str) -> list[str]:
    """Shell lines of fenced blocks (continuation lines joined) and inline code spans."""
    out = []
    for block in re.findall(r"```[a-z]*\n(.*?)```", text, flags=re.S):
        out += block.replace("\\\n", " ").splitlines()
    prose = re.sub(r"```.*?```", "", text, flags=re.S)
    out += re.findall(r"`([^`\n]+)`", prose)
    return out


def _option_drift(text: str, options: dict[str, set[str]]) -> list[str]:
    """``wmrctl CMD ... --opt`` with an option CMD does not have; any ``--opt`` named in
    the text that no wmrctl command has (and that is not another program's)."""
    every = set().union(*options.values())
    bad = []
    for snip in _code_snippets(text):
        snip = snip.split("#")[0]  # a shell comment is prose
        # a command: wmrctl at the start of a line, after a prompt, a pipe, ;, &&, ( or -m, and
        # variables set before it; not a message quoted in the text ("... text wmrctl wrote")
        for m in re.finditer(r"(?:^|[;|&($]|-m)\s*(?:[A-Z_][A-Z0-9_]*=\S*\s+)*\bwmrctl\s+([a-z]+)\b", snip, flags=re.M):
            cmd = m.group(1)
            if cmd not in options:
                bad.append(f"`{snip.strip()}`: no command {cmd!r}")
                continue
            rest = re.split(r"\bwmrctl\s+[a-z]+\b|[;|&]", snip[m.end():])[0]
            for opt in re.findall(r"(?<![\w-])(--?[a-zA-Z][\w-]*)", rest):
                if opt not in options[cmd] and opt not in FOREIGN_OPTIONS:
                    bad.append(f"`{snip.strip()}`: wmrctl {cmd} has no option {opt}")
    for opt in set(re.findall(r"(?<![\w-])(--[a-z][a-z0-9-]*)", text)):
        if opt not in every and opt not in FOREIGN_OPTIONS:
            bad.append(f"{opt}: no wmrctl command has it")
    return bad


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_option_the_docs_name_exists(doc):
    bad = _option_drift(doc.read_text(encoding="utf-8"), _cli_options())
    assert not bad, f"{doc.name}: " + "; ".join(sorted(set(bad)))


def test_option_checker_sees_an_option_of_another_command_and_one_of_none():
    options = _cli_options()
    assert "--dry-run" in options["sweep"] and "--dry-run" not in options["simulate"]
    text = ("```bash\nwmrctl sweep s.yaml --dry-run -j 2\nwmrctl simulate c.yaml \\\n    --dry-run\n```\n"
            "Use `wmrctl compare dsc --no-plots` or `--gone-option`; `wmrctl frobnicate`.\n")
    assert sorted(_option_drift(text, options)) == sorted([
        "`wmrctl simulate c.yaml      --dry-run`: wmrctl simulate has no option --dry-run",
        "--gone-option: no wmrctl command has it",
        "`wmrctl frobnicate`: no command 'frobnicate'"])


def _schema_has(schema: dict, parts: list[str]) -> bool:
    """Whether a dotted path names a field of a JSON Schema (any branch of a union; list
    items by index or directly, as ``disturbances.Fc`` names the field of an entry)."""
    defs = schema.get("$defs", {})

    def branches(s):
        while "$ref" in s:
            s = defs[s["$ref"].rsplit("/", 1)[-1]]
        subs = [b for k in ("anyOf", "oneOf", "allOf") for b in s.get(k, [])]
        return [x for b in subs for x in branches(b)] if subs else [s]

    def walk(s, parts):
        if not parts:
            return True
        head, rest = parts[0], parts[1:]
        for b in branches(s):
            if "items" in b and ((head.isdigit() and walk(b["items"], rest)) or walk(b["items"], parts)):
                return True
            if head in b.get("properties", {}) and walk(b["properties"][head], rest):
                return True
        return False

    return walk(schema, parts)


def _field_drift(text: str) -> list[str]:
    """Dotted scenario field paths (``controller.k_projection.k_min``) named in the text
    that the scenario schema does not have.  Table rows of a fault matrix (lines starting
    with ``| <number>``) name wrong fields on purpose and are skipped; so are file names
    (``metrics.csv``) and placeholders in capitals (``controller.FIELD``)."""
    from wmrctl.scenario import schema as C

    schema = C.Scenario.model_json_schema()
    sections = "|".join(C.Scenario.model_fields)
    text = "\n".join(line for line in text.splitlines() if not re.match(r"\| *\d+[a-z]? *\|", line))
    bad = []
    for m in re.finditer(rf"(?<![\w/.-])((?:{sections})(?:\.[A-Za-z_]\w*)+)", text):
        path = m.group(1)
        parts = path.split(".")
        if parts[-1] in ("csv", "py", "md", "yaml", "txt", "png", "json") or any(p.isupper() for p in parts):
            continue
        if not _schema_has(schema, parts):
            bad.append(path)
    return bad


@pytest.mark.parametrize("doc", [d for d in DOCS if d.name != "config-reference.md"],
                         ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_scenario_field_the_docs_name_exists(doc):
    bad = _field_drift(doc.read_text(encoding="utf-8"))
    assert not bad, f"{doc.name} names fields the scenario schema does not have: {sorted(set(bad))}"


def test_field_checker_sees_a_renamed_field():
    ok = "`controller.k_projection.k_min`, `disturbances.Fc`, `sensors.noise.seed`, `metrics.csv`, `controller.FIELD`"
    assert _field_drift(ok) == []
    assert _field_drift("set `controller.k_projection.kmin` or `simulation.step`\n| 12 | `plant.nope` |") == [
        "controller.k_projection.kmin", "simulation.step"]


def test_layout_page_names_every_module():
    text = (ROOT / "docs" / "layout.md").read_text(encoding="utf-8")
    missing = [p.relative_to(ROOT).as_posix() for p in sorted((ROOT / "wmrctl").rglob("*.py"))
               if p.name not in ("__init__.py", "__main__.py") and not re.search(rf"\b{re.escape(p.name)}\b", text)]
    assert not missing, f"docs/layout.md does not name: {missing}"


def test_shipped_sweep_job_counts_are_what_the_sweep_counts():
    """The job counts of docs/sweeps.md's table of shipped sweeps (and the README's
    dry-run comment) are what ``wmrctl sweep FILE --dry-run`` counts."""
    from wmrctl.scenario import sweep as S

    rows = re.findall(r"^\| `([\w-]+\.yaml)` \| ([\d,]+) \|", (ROOT / "docs" / "sweeps.md").read_text(encoding="utf-8"), flags=re.M)
    assert len(rows) == len(list((ROOT / "configs" / "sweeps").glob("*.yaml"))), rows
    for name, n in rows:
        assert S.count(S.load(ROOT / "configs" / "sweeps" / name)) == int(n.replace(",", "")), name
    readme = (ROOT / "README.md").read_text(encoding="utf-8")
    m = re.search(r"wmrctl sweep configs/sweeps/(\S+) --dry-run\s+# ([\d,]+) jobs", readme)
    assert m and S.count(S.load(ROOT / "configs" / "sweeps" / m.group(1))) == int(m.group(2).replace(",", ""))


SYMBOLS = {"τ": ("tau",), "η1": ("eta1",), "η2": ("eta2",), "η3": ("eta3",), "ε": ("eps",), "σ": ("sigma",),
           "θ̂(0)": ("theta1_hat0", "theta2_hat0"), "d̂(0)": ("d_hat0",)}


def _quoted_defaults(cell: str) -> dict[str, float]:
    """``k1 = k2 = 20, m3 = 0.05, τ = 0.01`` -> {k1: 20, k2: 20, m3: 0.05, tau: 0.01}
    (a value that is not a number, ``k̂(0) = nominal k``, is left out)."""
    out = {}
    cell = re.sub(r"\(\d+\):|\bobserver\b", "", cell)  # "(50): k1 = 4", "observer c1 = 20"
    for piece in re.split(r"[,;]", cell):
        names = [x.strip() for x in piece.split("=")]
        if len(names) < 2:
            continue
        try:
            value = float(names[-1].replace("−", "-"))
        except ValueError:
            continue
        for sym in names[:-1]:
            for name in SYMBOLS.get(sym, (sym,)):
                out[name] = value
    return out


def test_defaults_quoted_in_the_docs_are_the_schemas():
    from wmrctl.scenario import schema as C

    text = (ROOT / "docs" / "controllers.md").read_text(encoding="utf-8")
    models = {"dsc": C.DSC, "nndsc": C.NNDSC, "nndsc-obs": C.Observer}
    seen = 0
    for kind, model in models.items():
        cell = re.search(rf"^\| `{re.escape(kind)}` \|[^|]*\|([^|]*)\|", text, flags=re.M).group(1)
        for name, value in _quoted_defaults(cell).items():
            target = C.Rbf if name == "sigma" else model
            assert target.model_fields[name].default == value, f"controllers.md: {kind} {name} = {value}"
            seen += 1
    nodes = re.search(r"(\d+) nodes over \[−?(-?[\d.]+), (-?[\d.]+)\]", text.replace("−", "-"))
    assert (int(nodes.group(1)), float(nodes.group(2)), float(nodes.group(3))) == (
        C.Rbf.model_fields["nodes"].default, C.Rbf.model_fields["centre_min"].default, C.Rbf.model_fields["centre_max"].default)
    assert seen >= 15, seen  # k1..k3, tau (dsc); k1..k3, m1..m3, eta1..eta3, eps, tau, sigma (nndsc); c1, c2
    results = (ROOT / "docs" / "results.md").read_text(encoding="utf-8")
    metrics = C.Scenario.model_fields["metrics"].annotation
    quoted = re.findall(r"`metrics\.(\w+)`[^`(]*\(default \*\*([\d.]+)", results)
    assert len(quoted) >= 4, quoted
    for name, value in quoted:
        assert metrics.model_fields[name].default == float(value), f"results.md: metrics.{name} = {value}"


def _named_paths(text: str) -> set[str]:
    """Repository paths the text names (``configs/robot/x.yaml``, ``bench/kproj_evidence.py``,
    ``tests/test_api.py``, ``wmrctl/engine/``), without placeholders (``<...>``, ``*``)."""
    found = re.findall(r"(?<![\w/.~$-])((?:configs|bench|tests|wmrctl)/[^\s`'\"()\[\],;:|]*)", text)
    found = {p.rstrip(".") for p in found}
    return {p for p in found if not re.search(r"[<>*]|/x\.yaml$|numba-$", p)}


@pytest.mark.parametrize("doc", DOCS, ids=lambda p: p.relative_to(ROOT).as_posix())
def test_every_repository_path_and_test_the_docs_name_exists(doc):
    text = doc.read_text(encoding="utf-8")
    missing = sorted(p for p in _named_paths(text) if not (ROOT / p).exists())
    for file, name in re.findall(r"(tests/test_\w+\.py)::(\w+)", text):
        if not re.search(rf"^(?:async )?def {name}\b", (ROOT / file).read_text(encoding="utf-8"), flags=re.M):
            missing.append(f"{file}::{name}")
    assert not missing, f"{doc.name} names what does not exist: {missing}"


def test_path_checker_sees_a_moved_file():
    assert _named_paths("`configs/paper/nominal-dsc.yaml`, tests/test_<module>.py, `configs/x.yaml`, "
                        "configs/gone.yaml. (`bench/RESULTS-*.txt`)") == {"configs/paper/nominal-dsc.yaml", "configs/gone.yaml"}


def test_equation_map_names_real_functions():
    """Every ``package/module.name`` of docs/paper.md's equation map is importable."""
    import importlib

    table = (ROOT / "docs" / "paper.md").read_text(encoding="utf-8").split("## Interpretations")[0]
    refs = re.findall(r"`((?:physics|engine|scenario|outputs|experiments)/[\w/]+)\.(\w+)`", table)
    assert len(refs) >= 20, refs
    bad = [f"{mod}.{name}" for mod, name in refs
           if not hasattr(importlib.import_module("wmrctl." + mod.replace("/", ".")), name)]
    assert not bad, f"docs/paper.md's equation map names what does not exist: {bad}"
