"""Fault matrix, input side: YAML, values, paths and command-line options.

Each row gives the files to write, the command, and what must come out: the exit code,
the first line of the message, a fragment of the line that names the problem (file,
line, field), no traceback, and the exact state of the results directory (how many
folders, and their status).  The table is listed in docs/reliability.md (section Input).
"""
from __future__ import annotations

import csv
import os
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from wmrctl.cli import app

ROOT = Path(__file__).resolve().parent.parent
CFG = "error: invalid configuration"
SHORT = "simulation: {duration: 0.1}\nmetrics: {steady_state_start: 0.05}\noutput: {plots: false}\n"


def _bomb(levels: int = 9) -> str:
    lines = ['a0: &a0 ["x","x","x","x","x","x","x","x","x"]']
    for i in range(1, levels):
        lines.append(f"a{i}: &a{i} [" + ",".join([f"*a{i - 1}"] * 9) + "]")
    return "\n".join(lines) + "\n"


def _deep_aliases() -> str:
    # every anchor nests 5 levels around the previous one: 40 levels, none deeper than 5 in the text
    lines = ["a0: &a0 [[[[[1]]]]]"]
    for i in range(1, 8):
        lines.append(f"a{i}: &a{i} [[[[[*a{i - 1}]]]]]")
    return "\n".join(lines) + "\n"


def _sweep(axes: dict, base: dict | None = None) -> str:
    return yaml.safe_dump({"name": "sw", "base": base or {"simulation": {"duration": 0.1}, "metrics": {"steady_state_start": 0.05}},
                           "axes": axes}, sort_keys=False)


BIG_GRID = {"grid": {"controller.type": ["nndsc"]} | {f"controller.k{i}": "linspace(1, 40, 1000)" for i in (1, 2, 3)} | {"plant.k_scale": "linspace(0.5, 3, 1000)"}}

# id: (files {name: text or bytes; "FIFO" makes a named pipe}, argv with {d} = the temp dir,
#      exit code, first line, fragment of the message, folders expected in the results dir)
CASES = {
    # --- YAML -----------------------------------------------------------------------
    "alias-bomb": ({"c.yaml": _bomb()}, ["simulate", "{d}/c.yaml"], 2, CFG,
                   "c.yaml:7: expands to more than 1,000,000 values through aliases", 0),
    "alias-recursive": ({"c.yaml": "a: &a [1, *a]\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                        "c.yaml:1: an alias refers to the collection that contains it", 0),
    "nesting-depth": ({"c.yaml": "a: " + "[" * 200 + "]" * 200 + "\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                      "c.yaml:1: nested more than 32 levels deep", 0),
    "nesting-depth-through-aliases": ({"c.yaml": _deep_aliases()}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                      "nested more than 32 levels deep through aliases", 0),
    "file-too-large": ({"c.yaml": "name: x\n" + "# padding\n" * 500_000}, ["simulate", "{d}/c.yaml"], 2, CFG,
                       "bytes is larger than 4,194,304 bytes", 0),
    "duplicate-key-top": ({"c.yaml": "name: a\ncontroller: {type: dsc}\nname: b\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                          "c.yaml:3: key 'name' is given twice in one mapping (first at line 1, again at line 3)", 0),
    "duplicate-key-nested": ({"c.yaml": "controller:\n  type: dsc\n  k1: 4\n  k1: 5\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                             "c.yaml:4: key 'k1' is given twice in one mapping (first at line 3, again at line 4)", 0),
    "duplicate-key-flow-mapping": ({"c.yaml": "name: x\ncontroller: {type: dsc, k1: 4, k1: 5}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                   "c.yaml:2: key 'k1' is given twice in one mapping (first at line 2 column 25, again at column 32)", 0),
    "duplicate-key-in-sweep-axes": ({"s.yaml": "name: s\naxes:\n  grid:\n    plant.k_scale: [1, 2]\n    plant.k_scale: [3]\n"},
                                    ["sweep", "{d}/s.yaml"], 2, CFG, "s.yaml:5: key 'plant.k_scale' is given twice", 0),
    "quoted-number-double": ({"c.yaml": "controller:\n  type: dsc\n  k1: \"20\"\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                             "c.yaml:3: controller.k1: a number given as a quoted string; write it without quotes (got '20')", 0),
    "quoted-number-single": ({"c.yaml": "simulation:\n  dt: '0.001'\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                             "c.yaml:2: simulation.dt: a number given as a quoted string", 0),
    "quoted-integer-nodes": ({"c.yaml": "controller:\n  type: nndsc\n  rbf: {nodes: \"11\"}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                             "c.yaml:3: controller.rbf.nodes: a number given as a quoted string", 0),
    "bool-for-number": ({"c.yaml": "controller: {type: dsc, k1: true}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                        "c.yaml:1: controller.k1: Input should be a valid number (got True)", 0),
    "exponent-without-dot-is-a-number": ({"c.yaml": "simulation: {dt: 1e-3, duration: 2e1}\n"}, ["validate", "{d}/c.yaml"], 0,
                                         "ok {d}/c.yaml (scenario)", None, 0),
    "python-tag": ({"c.yaml": "name: !!python/object/apply:os.system ['true']\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                   "c.yaml:1:7: invalid YAML: tag refused", 0),
    "custom-tag": ({"c.yaml": "name: !mine x\n"}, ["simulate", "{d}/c.yaml"], 2, CFG, "invalid YAML: tag refused", 0),
    "binary-garbage": ({"c.yaml": b"\x89PNG\r\n\x1a\n\x00\xff\xfe"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                       "c.yaml: not UTF-8 text (byte 0)", 0),
    "nul-bytes": ({"c.yaml": "name: x\n\x00\x00\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                  "c.yaml:2:1: invalid YAML: control character #x0000 is not allowed in YAML text", 0),
    "controller-without-type": ({"c.yaml": "controller: {k1: 3}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                "c.yaml:1: controller: 'type' is missing; expected one of 'dsc', 'dsc-obs', 'nndsc', 'nndsc-obs'", 0),
    "bom-and-crlf-valid": ({"c.yaml": "\ufeffname: bom\r\ncontroller: {type: dsc}\r\n".encode()}, ["validate", "{d}/c.yaml"], 0,
                           "ok {d}/c.yaml (scenario)", None, 0),
    "bom-and-crlf-lines-kept": ({"c.yaml": "\ufeffname: bom\r\ncontroller:\r\n  k1: \"4\"\r\n  type: dsc\r\n".encode()},
                                ["simulate", "{d}/c.yaml"], 2, CFG, "c.yaml:3: controller.k1: a number given as a quoted string", 0),
    "tab-indentation": ({"c.yaml": "controller:\n\ttype: dsc\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                        "c.yaml:2:1: tab used for indentation", 0),
    "only-comments": ({"c.yaml": "# nothing\n\n"}, ["simulate", "{d}/c.yaml"], 2, CFG, "c.yaml:", 0),
    "top-level-list": ({"c.yaml": "- 1\n- 2\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                       "c.yaml:1: expected a mapping of settings at the top level, found list", 0),
    "nan-value": ({"c.yaml": "controller: {type: dsc, k1: .nan}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                  "c.yaml:1: controller.k1: nan is not a finite number", 0),
    "set-alias-bomb": ({"c.yaml": "name: x\n"}, ["simulate", "{d}/c.yaml", "--set",
                                                 "name=" + _bomb(8).replace("\n", ", ").replace("a0:", "{a0:").rstrip(", ") + "}"],
                       2, CFG, "value is not valid YAML: expands to more than", 0),
    "quoted-number-in-sweep-axis": ({"s.yaml": _sweep({"grid": {"controller.k1": ["20", 30]}},
                                                      {"controller": {"type": "dsc"}, "simulation": {"duration": 0.1},
                                                       "metrics": {"steady_state_start": 0.05}})},
                                    ["sweep", "{d}/s.yaml"], 2, CFG, "controller.k1: a number given as a quoted string", 0),
    "quoted-number-in-expect": ({"c.yaml": "name: x\nexpect:\n  values:\n    x: {settling_time_v: \"0.1\"}\n"}, ["validate", "{d}/c.yaml"],
                                2, "invalid {d}/c.yaml", "c.yaml:4: expect.values.x.settling_time_v: a number given as a quoted string", 0),
    "merge-key-bomb": ({"c.yaml": "a: &a {x1: 1, x2: 1, x3: 1}\nb: &b {<<: [*a], y: [" + ",".join(["*a"] * 30) + "]}\n"
                        + "".join(f"{n}: &{n} [" + ",".join([f"*{p}"] * 30) + "]\n" for p, n in (("b", "c"), ("c", "d"), ("d", "e")))},
                       ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml", "expands to more than 1,000,000 values through aliases", 0),
    "symlink-to-dev-zero": ({"z.yaml": "SYMLINK:/dev/zero"}, ["simulate", "{d}/z.yaml"], 2, CFG,
                            "z.yaml: is a character device, not a regular file", 0),
    "set-quoted-number": ({"c.yaml": "controller: {type: dsc}\n"}, ["simulate", "{d}/c.yaml", "--set", "controller.k1=\"20\""],
                          2, CFG, "controller.k1: a number given as a quoted string", 0),
    # --- values ---------------------------------------------------------------------
    "negative-friction": ({"c.yaml": "disturbances:\n  - type: friction\n    Fc: -1.5\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                          "c.yaml:3: disturbances[0].Fc: Input should be greater than or equal to 0", 0),
    "negative-viscous-friction": ({"c.yaml": "disturbances: [{type: friction, B: -0.8}]\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                  "disturbances[0].B: Input should be greater than or equal to 0", 0),
    "rbf-width-underflows": ({"c.yaml": "controller: {type: nndsc, rbf: {sigma: 1.0e-300}}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                             "controller.rbf: sigma (1e-300) must be at least 0.376", 0),
    "rbf-centres-coincide": ({"c.yaml": "controller: {type: nndsc, rbf: {centre_min: 1, centre_max: 1}}\n"},
                             ["simulate", "{d}/c.yaml"], 2, CFG, "centre_max must be above centre_min for 11 nodes", 0),
    "wheel-radius-overflows": ({"c.yaml": "plant: {r: 1.0e+300}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                               "c.yaml:1: plant.r: Input should be less than or equal to 10", 0),
    "drive-gain-tiny": ({"c.yaml": "plant: {k: 1.0e-300}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                        "plant.k: Input should be greater than or equal to 0.000001 (got 1e-300)", 0),
    "motor-gain-out-of-range": ({"c.yaml": "plant: {motor: {i: 1.0e+4, km: 1.0e+3, Ra: 1.0e-6}}\n"}, ["simulate", "{d}/c.yaml"],
                                2, CFG, "plant: motor gives k = i*km/Ra = 1e+13, outside 1e-6 to 1e6", 0),
    "projection-bounds-crossed": ({"c.yaml": "controller: {type: nndsc, k_projection: {k_min: 5, k_max: 1}}\n"},
                                  ["simulate", "{d}/c.yaml"], 2, CFG, "k_max (1.0) must be above k_min (5.0)", 0),
    # one bound given, the other from the plant's nominal k (k/20, 50 k): the default is named
    "projection-bound-past-default": ({"c.yaml": "controller:\n  type: nndsc\n  k_projection: {k_min: 200}\n"},
                                      ["simulate", "{d}/c.yaml"], 2, CFG,
                                      "c.yaml:3: controller.k_projection.k_max: defaults to 100 (50 x the nominal k 2), "
                                      "not above k_min (200); give k_max too", 0),
    "projection-bound-below-burger-default": ({"c.yaml": "plant: {preset: turtlebot3-burger}\ncontroller: {type: nndsc, "
                                               "k_projection: {k_max: 0.005}}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                              "controller.k_projection.k_min: defaults to 0.0063065 (the nominal k 0.12613 "
                                              "/ 20), not below k_max (0.005)", 0),
    "huge-initial-state-diverges": ({"c.yaml": "initial_state: {v: 1.0e+300}\n" + SHORT}, ["simulate", "{d}/c.yaml"], 1,
                                    "metrics", "diverged", ["diverged"]),
    # the printed law (no projection, which would clamp k_hat(0) to k_max): the overflow class itself
    "huge-k-hat0-diverges": ({"c.yaml": "controller: {type: nndsc, k_hat0: 1.0e+300, k_projection: {enabled: false}}\n" + SHORT}, ["simulate", "{d}/c.yaml"], 1,
                             "metrics", "diverged at", ["diverged"]),
    "sweep-extreme-values": ({"s.yaml": _sweep({"grid": {"controller.k_hat0": [2.0, 1.0e+300]}},
                                               {"controller": {"type": "nndsc", "k_projection": {"enabled": False}},
                                                "metrics": {"steady_state_start": 0.05},
                                                "simulation": {"duration": 0.1, "divergence_limit": 1.7e308}})},
                             ["sweep", "{d}/s.yaml", "--jobs", "1", "--no-plots"], 0, None,
                             "job-00001: diverged (output k_hat reached 1e+300 (beyond 1e+150) at t = 0 s)", [["ok", "diverged"]]),
    "axis-too-long": ({"s.yaml": _sweep({"grid": {"plant.k_scale": "range(0, 1e300, 1e-300)"}})}, ["sweep", "{d}/s.yaml"], 2, CFG,
                      "axes.grid: plant.k_scale: range has more than 9,007,199,254,740,992 values", 0),
    "linspace-span-overflows": ({"s.yaml": _sweep({"grid": {"plant.k_scale": "linspace(-1e308, 1e308, 3)"}})},
                                ["sweep", "{d}/s.yaml"], 2, CFG, "needs finite ends whose difference is finite", 0),
    "random-too-many-samples": ({"s.yaml": _sweep({"random": {"n": 10**8, "params": {"plant.M": {"dist": "uniform", "low": 5, "high": 9}}}})},
                                ["sweep", "{d}/s.yaml"], 2, CFG, "axes.random.n: Input should be less than or equal to 10000000", 0),
    "dry-run-1e12-jobs": ({"s.yaml": _sweep(BIG_GRID)}, ["sweep", "{d}/s.yaml", "--dry-run"], 0, None, "1000000000000 jobs", 0),
    "validate-1e12-jobs": ({"s.yaml": _sweep(BIG_GRID)}, ["validate", "{d}/s.yaml"], 0,
                           "ok {d}/s.yaml (sweep; 1,000,000,000,000 jobs, the first 4,096 and the last validated)", None, 0),
    "1e12-jobs-without-yes": ({"s.yaml": _sweep(BIG_GRID)}, ["sweep", "{d}/s.yaml"], 2,
                              "error: {d}/s.yaml: this sweep has 1,000,000,000,000 jobs (more than 100,000); check its axes, "
                              "or pass --yes to run it", None, 0),
    # --- paths ----------------------------------------------------------------------
    "fifo-as-config": ({"c.yaml": "FIFO"}, ["simulate", "{d}/c.yaml"], 2, CFG, "c.yaml: is a FIFO (named pipe), not a regular file", 0),
    "dev-zero-as-config": ({}, ["simulate", "/dev/zero"], 2, CFG, "/dev/zero: is a character device, not a regular file", 0),
    "dev-null-as-config": ({}, ["validate", "/dev/null"], 2, "invalid /dev/null", "is a character device", 0),
    "directory-as-config": ({"sub/x.yaml": "name: x\n"}, ["simulate", "{d}/sub"], 2, CFG, "sub: is a directory, expected a YAML file", 0),
    "missing-config": ({}, ["simulate", "{d}/nope.yaml"], 2, CFG, "nope.yaml: no such file", 0),
    "dangling-symlink": ({"link.yaml": "SYMLINK:gone.yaml"}, ["simulate", "{d}/link.yaml"], 2, CFG,
                         "link.yaml: no such file (a dangling symbolic link)", 0),
    "fifo-as-sweep-base": ({"s.yaml": "name: s\nbase: base.yaml\naxes: {grid: {plant.k_scale: [1, 2]}}\n", "base.yaml": "FIFO"},
                           ["sweep", "{d}/s.yaml", "--dry-run"], 2, CFG, "base.yaml: is a FIFO (named pipe)", 0),
    # --- command line ---------------------------------------------------------------
    "jobs-zero": ({"s.yaml": _sweep({"grid": {"plant.k_scale": [1]}})}, ["sweep", "{d}/s.yaml", "--jobs", "0"], 2,
                  "Usage: wmrctl sweep [OPTIONS] {{config}}", "Invalid value for '--jobs' / '-j'", 0),
    "jobs-capped": ({"s.yaml": _sweep({"grid": {"plant.k_scale": [1]}})}, ["sweep", "{d}/s.yaml", "--jobs", "64", "--no-plots"], 0,
                    "note: --jobs 64 lowered to 1 (1 job)", None, [["ok"]]),
    "bad-executor": ({"s.yaml": _sweep({"grid": {"plant.k_scale": [1]}})}, ["sweep", "{d}/s.yaml", "--executor", "mpi"], 2,
                     "error: --executor must be local or dask, got 'mpi'", None, 0),
    "unknown-option": ({"c.yaml": "name: x\n"}, ["simulate", "{d}/c.yaml", "--bogus"], 2,
                       "Usage: wmrctl simulate [OPTIONS] {{config}} [KEY=VALUE]...", "No such option: --bogus", 0),
    "set-without-equals": ({"c.yaml": "name: x\n"}, ["simulate", "{d}/c.yaml", "--set", "controller.k1"], 2, CFG,
                           "--set 'controller.k1': expected dotted.key=value", 0),
    "set-unknown-key": ({"c.yaml": "controller: {type: dsc}\n"}, ["simulate", "{d}/c.yaml", "--set", "controller.kk1=3"], 2, CFG,
                        "controller.kk1: unknown key; did you mean 'k1'?", 0),
    # --- precise messages (an adversarial pass: right in kind, imprecise in words) -----
    # a field of another controller type: said so, never "did you mean" the key itself
    "msg-dsc-has-no-rbf": ({"c.yaml": "name: x\ncontroller:\n  type: dsc\n  rbf: {nodes: 5}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                           "c.yaml:4: controller.rbf: not a field of the dsc controller; nndsc, nndsc-obs have it", 0),
    "msg-nndsc-has-no-observer": ({"c.yaml": "controller:\n  type: nndsc\n  observer: {c1: 5}\n"}, ["validate", "{d}/c.yaml"], 2,
                                  "invalid {d}/c.yaml", "c.yaml:3: controller.observer: not a field of the nndsc controller; dsc-obs, nndsc-obs have it", 0),
    "msg-dsc-has-no-k-projection": ({"c.yaml": "controller: {type: dsc, k_projection: {enabled: false}}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                    "c.yaml:1: controller.k_projection: not a field of the dsc controller; nndsc, nndsc-obs have it", 0),
    # a default beside the key, in the section the --set made: named by the option and its own path
    "msg-set-beside-its-key": ({"c.yaml": "controller: {type: nndsc}\n"},
                               ["simulate", "{d}/c.yaml", "--set", "controller.k_projection.k_min=200"], 2, CFG,
                               "--set controller.k_projection.k_min (controller.k_projection.k_max): defaults to 100", 0),
    "msg-set-section-check": ({"c.yaml": "name: x\n"}, ["simulate", "{d}/c.yaml", "--set", "sensors.noise.v=0.1"], 2, CFG,
                              "c.yaml: --set sensors.noise.v: needs controller.rate_hz", 0),
    "msg-set-field-of-another-type": ({"c.yaml": "controller: {type: dsc}\n"}, ["simulate", "{d}/c.yaml", "--set", "controller.rbf.nodes=3"],
                                      2, CFG, "{d}/c.yaml: --set controller.rbf.nodes: not a field of the dsc controller; nndsc, nndsc-obs have it", 0),
    "msg-axis-makes-a-section-of-another-type": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes:\n  grid:\n    controller.rbf.nodes: [3, 5]\n"},
                                                 ["sweep", "{d}/s.yaml"], 2, CFG,
                                                 "{d}/s.yaml:5: axes.grid.controller.rbf.nodes: not a field of the dsc controller; nndsc, nndsc-obs have it", 0),
    "msg-variant-makes-a-section-of-another-type": ({"c.yaml": "controllers: [dsc]\nvariants:\n  - {label: v, set: {controller.rbf.nodes: 3}}\n"},
                                                    ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                                    "[dsc v] {d}/c.yaml:3: variants[0].set.controller.rbf.nodes: not a field of the dsc controller", 0),
    "msg-compare-gains-field-of-another-type": ({"c.yaml": "controllers: [dsc, nndsc]\ngains:\n  dsc:\n    rbf: {nodes: 5}\n"},
                                                ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                                "[dsc] {d}/c.yaml:4: gains.dsc.rbf: not a field of the dsc controller; nndsc, nndsc-obs have it", 0),
    "msg-sweep-inline-base-field-of-another-type": ({"s.yaml": "name: s\nbase:\n  controller:\n    type: dsc\n    observer: {c1: 3}\n"
                                                               "axes: {grid: {controller.k1: [1, 2]}}\n"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                                                    "s.yaml:5: base.controller.observer: not a field of the dsc controller; dsc-obs, nndsc-obs have it", 0),
    "msg-sweep-file-base-field-of-another-type": ({"s.yaml": "name: s\nbase: b.yaml\naxes: {grid: {controller.k1: [1, 2]}}\n",
                                                   "b.yaml": "controller:\n  type: nndsc\n  observer: {c2: 3}\n"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                                                  "base: {d}/b.yaml:3: controller.observer: not a field of the nndsc controller", 0),
    # a base that is not a scenario: said so, at the line of base:
    "msg-sweep-base-is-a-sweep": ({"s.yaml": "name: s\ndescription: x\nbase: inner.yaml\naxes: {grid: {controller.k1: [1, 2]}}\n",
                                   "inner.yaml": "name: i\nbase: c.yaml\naxes: {grid: {controller.k2: [1]}}\n", "c.yaml": "name: x\n"},
                                  ["sweep", "{d}/s.yaml"], 2, CFG,
                                  "s.yaml:3: base: inner.yaml is a sweep file (it has base, axes or plot_metrics); "
                                  "the base of a sweep file must be a scenario file", 0),
    "msg-sweep-base-is-a-compare": ({"s.yaml": "name: s\nbase: cmp.yaml\naxes: {grid: {controller.k1: [1, 2]}}\n", "cmp.yaml": "controllers: [dsc]\n"},
                                    ["validate", "{d}/s.yaml"], 2, "invalid {d}/s.yaml", "s.yaml:2: base: cmp.yaml is a compare file", 0),
    "msg-sweep-inline-base-is-a-sweep": ({"s.yaml": "name: s\nbase:\n  base: c.yaml\n  axes: {}\naxes: {grid: {controller.k1: [1]}}\n",
                                         "c.yaml": "name: x\n"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                                        "s.yaml:2: base: an inline sweep (it has base, axes or plot_metrics); the base of a sweep file must be a scenario", 0),
    "msg-tune-base-is-a-sweep": ({"t.yaml": "kind: tune\nname: t\nbase: inner.yaml\nparams:\n  controller.k1: {low: 1, high: 5}\n"
                                            "objective: {terms: {ss_max_abs_error_phi: 1}}\nsearch: {generations: 1, population: 5}\n",
                                  "inner.yaml": "name: i\nbase: c.yaml\naxes: {grid: {controller.k2: [1]}}\n", "c.yaml": "name: x\n"},
                                 ["tune", "{d}/t.yaml", "-o", "{d}/../results"], 2, CFG,
                                 "t.yaml:3: base: inner.yaml is a sweep file (it has base, axes or plot_metrics); "
                                 "the base of a tune file must be a scenario file", 0),
    # a file of another kind given to a command: said so, with the command that runs it
    "msg-simulate-a-sweep-file": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes: {grid: {controller.k1: [1, 2]}}\n"},
                                  ["simulate", "{d}/s.yaml"], 2, CFG, "s.yaml:2: base: this is a sweep file (it has base, axes or plot_metrics), "
                                  "not a scenario file; run it with wmrctl sweep {d}/s.yaml", 0),
    "msg-sweep-a-compare-file": ({"c.yaml": "name: c\ncontrollers: [dsc]\n"}, ["sweep", "{d}/c.yaml"], 2, CFG,
                                 "c.yaml:2: controllers: this is a compare file (it has scenario, controllers, gains, variants or figures), "
                                 "not a sweep or scenario file; run it with wmrctl compare --config {d}/c.yaml", 0),
    "msg-compare-a-sweep-file": ({"s.yaml": "name: s\naxes: {grid: {controller.k1: [1, 2]}}\n"},
                                 ["compare", "--config", "{d}/s.yaml", "-o", "{d}/../results"], 2, CFG,
                                 "s.yaml:2: axes: this is a sweep file (it has base, axes or plot_metrics), not a compare or scenario file", 0),
    "msg-falsify-a-tune-file": ({"t.yaml": "kind: tune\nname: t\nbase: {}\nparams:\n  controller.k1: {low: 1, high: 5}\n"
                                           "objective: {terms: {ss_max_abs_error_phi: 1}}\n"}, ["falsify", "{d}/t.yaml", "-o", "{d}/../results"],
                                2, CFG, "t.yaml:1: kind: this is a tune file (it has kind: tune), not a falsify file; run it with wmrctl tune", 0),
    "msg-tune-file-without-its-kind": ({"t.yaml": "name: t\nbase: {}\nscenarios: [{label: a, set: {plant.k_scale: -2}}]\nparams:\n"
                                                  "  controller.k1: {low: 1, high: 5}\nobjective: {terms: {ss_max_abs_error_phi: 1}}\n"},
                                       ["tune", "{d}/t.yaml", "-o", "{d}/../results"], 2, CFG,
                                       "t.yaml:3: scenarios[0].set.plant.k_scale: Input should be greater than or equal to 0.001", 0),
    "msg-compare-a-file-as-a-controller": ({"c.yaml": "name: c\n"}, ["compare", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                           "is unknown; choose from dsc, dsc-obs, nndsc, nndsc-obs, pid, smc, "
                                           "backstepping ('{d}/c.yaml' is a file: pass it with --config/-c {d}/c.yaml)", 0),
    # an index into a list that is not there, or past its end: how many entries, which index
    "msg-set-index-of-missing-list": ({"c.yaml": "name: x\n"}, ["simulate", "{d}/c.yaml", "--set", "disturbances.0.Fc=2"], 2, CFG,
                                      "--set disturbances.0.Fc: disturbances does not exist, so it has no entry 0", 0),
    "msg-set-index-of-empty-list": ({"c.yaml": "disturbances: []\n"}, ["simulate", "{d}/c.yaml", "--set", "disturbances.0.Fc=2"], 2, CFG,
                                    "--set disturbances.0.Fc: disturbances has 0 entries; index 0 was asked for", 0),
    "msg-set-name-for-an-index": ({"c.yaml": "disturbances: [{type: friction}]\n"}, ["simulate", "{d}/c.yaml", "--set", "disturbances.Fc=2"],
                                  2, CFG, "--set disturbances.Fc: disturbances is a list: give an index, not 'Fc'; disturbances has 1 entry (index 0)", 0),
    "msg-axis-index-past-the-end": ({"s.yaml": "name: s\nbase:\n  disturbances: [{type: friction}]\naxes:\n  grid: {disturbances.1.B: [1, 2]}\n"},
                                    ["sweep", "{d}/s.yaml"], 2, CFG,
                                    "s.yaml:5: axes.grid.disturbances.1.B: disturbances has 1 entry (index 0); index 1 was asked for", 0),
    "msg-variant-index-past-the-end": ({"c.yaml": "controllers: [dsc]\nscenario: {disturbances: [{type: friction}, {type: step}]}\n"
                                                  "variants:\n  - {label: v, set: {disturbances.2.Fc: 1}}\n"},
                                       ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                       "c.yaml:4: variants[0].set.disturbances.2.Fc: disturbances has 2 entries (indices 0 to 1); index 2 was asked for", 0),
    # a job or a run built from several places: the line where the bad value was written
    "msg-sweep-job-error-at-its-axis": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes:\n  grid:\n    controller.k1: [1, -2]\n"},
                                        ["sweep", "{d}/s.yaml"], 2, CFG,
                                        "job-00001 {'controller.k1': -2}: {d}/s.yaml:5: axes.grid.controller.k1: Input should be greater than 0 (got -2)", 0),
    "msg-sweep-job-error-of-a-command-line-axis": ({"c.yaml": "controller: {type: dsc}\n"}, ["sweep", "{d}/c.yaml", "--axis", "controller.k1=[1,-2]"],
                                                   2, CFG, "{d}/c.yaml: --axis controller.k1: Input should be greater than 0 (got -2)", 0),
    "msg-compare-variant-value-at-its-line": ({"c.yaml": "controllers: [dsc]\nvariants:\n  - label: v1\n    set: {plant.k_scale: -1}\n"},
                                              ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                              "[dsc v1] {d}/c.yaml:4: variants[0].set.plant.k_scale: Input should be greater than or equal to 0.001", 0),
    # a symbolic link loop (ELOOP) is not a dangling link
    "msg-config-symlink-loop": ({"a.yaml": "SYMLINK:b.yaml", "b.yaml": "SYMLINK:a.yaml"}, ["simulate", "{d}/a.yaml"], 2, CFG,
                                "{d}/a.yaml: a symbolic link loop ({d}/a.yaml -> {d}/b.yaml -> {d}/a.yaml)", 0),
    "msg-config-links-to-itself": ({"self.yaml": "SYMLINK:self.yaml"}, ["validate", "{d}/self.yaml"], 2, "invalid {d}/self.yaml",
                                   "{d}/self.yaml: a symbolic link loop ({d}/self.yaml -> {d}/self.yaml)", 0),
    "msg-symlink-loop-in-the-path": ({"ld": "SYMLINK:ld"}, ["simulate", "{d}/ld/c.yaml"], 2, CFG, "ld/c.yaml: a symbolic link loop in its path", 0),
    "msg-sweep-base-symlink-loop": ({"s.yaml": "name: s\nbase: a.yaml\naxes: {grid: {controller.k1: [1, 2]}}\n", "a.yaml": "SYMLINK:b.yaml",
                                     "b.yaml": "SYMLINK:a.yaml"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                                    "s.yaml:2: base: {d}/a.yaml: a symbolic link loop ({d}/a.yaml -> {d}/b.yaml -> {d}/a.yaml)", 0),
    # a value reached through an alias: the line where the alias is used, and the anchor's
    "msg-alias-of-a-mapping": ({"c.yaml": "x-ctl: &ctl\n  type: dsc\n  k1: abc\nname: a\ncontroller: *ctl\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                               "c.yaml:5: controller.k1: Input should be a valid number (got 'abc') "
                               "(through the alias *ctl, anchor &ctl at line 1; this value is at line 3)", 0),
    "msg-alias-in-a-list": ({"c.yaml": "name: a\ndisturbances:\n  - &f {type: friction, Fc: -1}\n  - *f\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                            "c.yaml:4: disturbances[1].Fc: Input should be greater than or equal to 0 (got -1) (through the alias *f, anchor &f at line 3)", 0),
    "msg-alias-of-the-wrong-type": ({"c.yaml": "x-g: &g\n  - 1\n  - 2\nname: a\ncontroller:\n  type: dsc\n  k1: *g\n"}, ["validate", "{d}/c.yaml"],
                                    2, "invalid {d}/c.yaml",
                                    "c.yaml:7: controller.k1: Input should be a valid number (through the alias *g, anchor &g at line 1)", 0),
    "msg-merge-key": ({"c.yaml": "x-defs:\n  c: &c\n    type: dsc\n    k1: abc\nname: a\ncontroller:\n  <<: *c\n  k2: 3\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                      "c.yaml:7: controller.k1: Input should be a valid number (got 'abc') (through the alias *c, anchor &c at line 2; this value is at line 4)", 0),
    "msg-alias-in-compare-gains": ({"c.yaml": "controllers: [dsc, nndsc]\ngains:\n  nndsc: &g {k1: 3, tau: -1}\n  dsc: *g\n"},
                                   ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                   "[dsc] {d}/c.yaml:4: gains.dsc.tau: Input should be greater than or equal to 0.000001 (got -1) "
                                   "(through the alias *g, anchor &g at line 3)", 0),
    "msg-alias-in-sweep-axes": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes:\n  grid:\n    controller.k1: &v [1, -2]\n"
                                           "    controller.k2: *v\n"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                                "{d}/s.yaml:6: axes.grid.controller.k2: Input should be greater than 0 (got -2) (through the alias *v, anchor &v at line 5)", 0),
    "msg-undefined-alias": ({"c.yaml": "name: a\ncontroller:\n  type: dsc\n  k1: *x\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                            "c.yaml:4:7: invalid YAML: found undefined alias 'x'", 0),
    # keys that are not text: at their line, shown as keys (not as list indices)
    "msg-integer-top-level-key": ({"c.yaml": "name: a\n1: foo\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                  "c.yaml:2: 1: a key must be a name (text), not an integer (1)", 0),
    "msg-integer-key-in-a-section": ({"c.yaml": "name: a\ncontroller: {type: dsc, 2: x}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                     "c.yaml:2: controller.2: a key must be a name (text), not an integer (2)", 0),
    "msg-boolean-key": ({"c.yaml": "name: a\ntrue: x\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                        "c.yaml:2: True: a key must be a name (text), not a boolean (True)", 0),
    "msg-null-and-date-keys": ({"c.yaml": "name: a\nnull: 3\n2020-01-01: x\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                               "c.yaml:3: 2020-01-01: a key must be a name (text), not a date (2020-01-01)", 0),
    "msg-integer-key-of-a-free-mapping": ({"c.yaml": "name: a\nexpect:\n  values:\n    3: {}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                          "c.yaml:4: expect.values.3: a key must be a name (text), not an integer (3)", 0),
    "msg-key-of-a-free-mapping-with-a-value": ({"c.yaml": "name: a\nexpect:\n  values:\n    3: 5\n"}, ["validate", "{d}/c.yaml"], 2,
                                               "invalid {d}/c.yaml", "c.yaml:4: expect.values.3: a key must be a name (text), not an integer (3)", 0),
    # a field taking one of several kinds ('preset' or a number): one bullet saying what it takes, from its schema
    "msg-union-u-max-negative": ({"c.yaml": "name: a\nactuator: {u_max: -12}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                 "c.yaml:2: actuator.u_max: 'preset', a number > 0 or null (got -12)", 0),
    "msg-union-u-max-zero": ({"c.yaml": "actuator:\n  u_max: 0\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                             "c.yaml:2: actuator.u_max: 'preset', a number > 0 or null (got 0)", 0),
    "msg-union-u-max-with-a-unit": ({"c.yaml": "actuator: {u_max: 12V}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                    "c.yaml:1: actuator.u_max: 'preset', a number > 0 or null (got '12V')", 0),
    "msg-union-u-max-quoted-number": ({"c.yaml": "actuator: {u_max: \"12\"}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                      "c.yaml:1: actuator.u_max: 'preset', a number > 0 or null (got '12'); "
                                      "a number given as a quoted string: write it without quotes", 0),
    "msg-union-rate-negative": ({"c.yaml": "controller: {type: dsc, rate_hz: -100}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                "c.yaml:1: controller.rate_hz: 'preset', a number > 0 or null (got -100)", 0),
    "msg-union-rate-zero": ({"c.yaml": "controller:\n  type: nndsc\n  rate_hz: 0\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                            "c.yaml:3: controller.rate_hz: 'preset', a number > 0 or null (got 0)", 0),
    "msg-union-rate-misspelt-preset": ({"c.yaml": "controller: {type: dsc, rate_hz: presets}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                       "c.yaml:1: controller.rate_hz: 'preset', a number > 0 or null (got 'presets')", 0),
    "msg-union-ticks-zero": ({"c.yaml": "controller: {type: dsc, rate_hz: 100}\nsensors:\n  encoders: {ticks_per_rev: 0}\n"},
                             ["simulate", "{d}/c.yaml"], 2, CFG,
                             "c.yaml:3: sensors.encoders.ticks_per_rev: 'preset' or a whole number from 1 to 1000000000 (got 0)", 0),
    "msg-union-ticks-fraction": ({"c.yaml": "controller: {type: dsc, rate_hz: 100}\nsensors: {encoders: {ticks_per_rev: 3.5}}\n"},
                                 ["simulate", "{d}/c.yaml"], 2, CFG,
                                 "c.yaml:2: sensors.encoders.ticks_per_rev: 'preset' or a whole number from 1 to 1000000000 (got 3.5)", 0),
    "msg-union-in-compare-gains": ({"c.yaml": "controllers: [dsc, nndsc]\ngains:\n  nndsc: {rate_hz: -100}\n"},
                                   ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                   "[nndsc] {d}/c.yaml:3: gains.nndsc.rate_hz: 'preset', a number > 0 or null (got -100)", 0),
    "msg-union-in-sweep-axis": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes:\n  grid:\n    actuator.u_max: [12, -12]\n"},
                                ["sweep", "{d}/s.yaml"], 2, CFG,
                                "job-00001 {'actuator.u_max': -12}: {d}/s.yaml:5: axes.grid.actuator.u_max: 'preset', a number > 0 or null (got -12)", 0),
    "msg-union-set-override": ({"c.yaml": "controller: {type: dsc}\n"}, ["simulate", "{d}/c.yaml", "--set", "controller.rate_hz=0"], 2, CFG,
                               "{d}/c.yaml: --set controller.rate_hz: 'preset', a number > 0 or null (got 0)", 0),
    "msg-union-sweep-axis-spec": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes:\n  grid:\n    controller.k1: 7\n"},
                                  ["sweep", "{d}/s.yaml"], 2, CFG, "s.yaml:5: axes.grid.controller.k1: a list or text (got 7)", 0),
    "msg-union-sweep-base": ({"s.yaml": "name: s\nbase: 5\naxes: {grid: {controller.k1: [1, 2]}}\n"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                             "s.yaml:2: base: text or a mapping (got 5)", 0),
    "msg-union-member-fails-inside": ({"s.yaml": "name: s\nbase: {1: x}\naxes: {grid: {controller.k1: [1, 2]}}\n"}, ["sweep", "{d}/s.yaml"],
                                      2, CFG, "s.yaml:2: base.1: a key must be a name (text), not an integer (1)", 0),
    # a key of another section: where it lives (in the file's own terms)
    "msg-key-of-another-section": ({"c.yaml": "name: a\ncontroller:\n  type: nndsc\n  freeze_adaptation: true\n"}, ["simulate", "{d}/c.yaml"],
                                   2, CFG, "c.yaml:4: controller.freeze_adaptation: not a field of controller; it is a field of actuator: "
                                   "actuator.freeze_adaptation", 0),
    "msg-key-of-another-section-at-the-top": ({"c.yaml": "name: a\nduration: 3\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                              "c.yaml:2: duration: not a top-level field; it is a field of simulation: simulation.duration", 0),
    "msg-key-of-a-subsection": ({"c.yaml": "sensors: {seed: 3}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                "c.yaml:1: sensors.seed: not a field of sensors; it is a field of sensors.noise: sensors.noise.seed", 0),
    "msg-key-of-a-list-item": ({"c.yaml": "plant: {Fc: 3}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                               "c.yaml:1: plant.Fc: not a field of plant; it is a field of disturbances[i]: disturbances[i].Fc (type friction)", 0),
    "msg-key-of-a-tagged-section": ({"c.yaml": "actuator: {rbf: {nodes: 3}}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                    "c.yaml:1: actuator.rbf: not a field of actuator; it is a field of controller: controller.rbf (type nndsc or nndsc-obs)", 0),
    "msg-key-of-another-section-in-compare-gains": ({"c.yaml": "controllers: [dsc, nndsc]\ngains:\n  nndsc:\n    freeze_adaptation: true\n"},
                                                    ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"], 2, CFG,
                                                    "[nndsc] {d}/c.yaml:4: gains.nndsc.freeze_adaptation: not a field of gains.nndsc; "
                                                    "it is a field of scenario.actuator: scenario.actuator.freeze_adaptation", 0),
    "msg-key-of-another-section-in-a-sweep-base": ({"s.yaml": "name: s\nbase:\n  controller: {type: dsc, seed: 3}\naxes: {grid: {controller.k1: [1, 2]}}\n"},
                                                   ["sweep", "{d}/s.yaml"], 2, CFG, "s.yaml:3: base.controller.seed: not a field of base.controller; "
                                                   "it is a field of base.sensors.noise: base.sensors.noise.seed", 0),
    "msg-key-of-another-section-set": ({"c.yaml": "controller: {type: dsc}\n"}, ["simulate", "{d}/c.yaml", "--set", "controller.freeze_adaptation=true"],
                                       2, CFG, "{d}/c.yaml: --set controller.freeze_adaptation: not a field of controller; it is a field of actuator: "
                                       "actuator.freeze_adaptation", 0),
    "msg-key-of-the-scenario-at-a-compare-top-level": ({"c.yaml": "controllers: [dsc]\nsimulation: {duration: 3}\n"}, ["validate", "{d}/c.yaml"],
                                                       2, "invalid {d}/c.yaml", "c.yaml:2: simulation: not a top-level field; it is a field of "
                                                       "scenario: scenario.simulation", 0),
    "msg-key-of-the-base-at-a-sweep-top-level": ({"s.yaml": "name: s\nbase: {}\naxes: {grid: {controller.k1: [1, 2]}}\nduration: 3\n"},
                                                 ["sweep", "{d}/s.yaml"], 2, CFG, "s.yaml:4: duration: not a top-level field; it is a field of "
                                                 "base.simulation: base.simulation.duration", 0),
    "msg-key-of-the-base-at-a-tune-top-level": ({"t.yaml": "kind: tune\nname: t\nbase: {}\nparams:\n  controller.k1: {low: 1, high: 5}\n"
                                                           "objective: {terms: {ss_max_abs_error_phi: 1}}\nactuator: {u_max: 3}\n"},
                                                ["tune", "{d}/t.yaml", "-o", "{d}/../results"], 2, CFG,
                                                "t.yaml:7: actuator: not a top-level field; it is a field of base: base.actuator", 0),
    # a check across fields: at the field the file gives, naming the other one and its default
    "msg-run-shorter-than-steady-window": ({"c.yaml": "name: a\nsimulation: {duration: 1}\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                           "c.yaml:2: simulation.duration: the default metrics.steady_state_start = 5 must be before the end of "
                                           "the run (simulation.duration = 1); lower metrics.steady_state_start or lengthen simulation.duration", 0),
    "msg-steady-window-after-a-default-run": ({"c.yaml": "name: a\nmetrics:\n  steady_state_start: 30\n"}, ["simulate", "{d}/c.yaml"], 2, CFG,
                                              "c.yaml:3: metrics.steady_state_start: 30 must be before the end of the run (the default "
                                              "simulation.duration = 20); lower metrics.steady_state_start or lengthen simulation.duration", 0),
    "msg-sample-interval-and-default-dt": ({"c.yaml": "output: {sample_interval: 0.0015}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                           "c.yaml:1: output.sample_interval: 0.0015 must be a whole multiple of the default simulation.dt = 0.001", 0),
    "msg-dt-and-default-duration": ({"c.yaml": "name: a\nsimulation: {dt: 0.003}\n"}, ["validate", "{d}/c.yaml"], 2, "invalid {d}/c.yaml",
                                    "c.yaml:2: simulation.dt: the default duration = 20 must be a whole number of steps (dt = 0.003)", 0),
    "msg-run-shorter-than-steady-window-in-compare": ({"c.yaml": "controllers: [dsc]\nscenario:\n  simulation: {duration: 1}\n"},
                                                      ["compare", "--config", "{d}/c.yaml", "-o", "{d}/../results"],
                                                      2, CFG, "[dsc] {d}/c.yaml:3: scenario.simulation.duration: the default metrics.steady_state_start = 5 "
                                                      "must be before the end of the run (simulation.duration = 1)", 0),
    "msg-run-shorter-than-steady-window-sweep-axis": ({"s.yaml": "name: s\nbase: {controller: {type: dsc}}\naxes:\n  grid:\n"
                                                                 "    simulation.duration: [1, 30]\n"}, ["sweep", "{d}/s.yaml"], 2, CFG,
                                                      "job-00000 {'simulation.duration': 1}: {d}/s.yaml:5: axes.grid.simulation.duration: the default "
                                                      "metrics.steady_state_start = 5 must be before the end of the run", 0),
    "msg-run-shorter-than-steady-window-set": ({"c.yaml": "controller: {type: dsc}\n"}, ["simulate", "{d}/c.yaml", "--set", "simulation.duration=2"],
                                               2, CFG, "{d}/c.yaml: --set simulation.duration: the default metrics.steady_state_start = 5 must be "
                                               "before the end of the run (simulation.duration = 2)", 0),
}


def _make(d: Path, files: dict) -> None:
    for name, content in files.items():
        p = d / name
        p.parent.mkdir(parents=True, exist_ok=True)
        if content == "FIFO":
            os.mkfifo(p)
        elif isinstance(content, str) and content.startswith("SYMLINK:"):
            p.symlink_to(d / content.split(":", 1)[1])
        elif isinstance(content, bytes):
            p.write_bytes(content)
        else:
            p.write_text(content, encoding="utf-8", newline="")


def _statuses(folder: Path) -> list:
    name = "summary.csv" if (folder / "summary.csv").exists() else "metrics.csv"
    with open(folder / name) as f:
        return [r["outcome"] for r in csv.DictReader(f)]


@pytest.mark.parametrize("case", sorted(CASES))
def test_fault(runner, tmp_path, case):
    files, argv, code, first, fragment, folders = CASES[case]
    d = tmp_path / "in"
    d.mkdir()
    _make(d, files)
    out = tmp_path / "results"
    args = [a.replace("{d}", str(d)) for a in argv]
    if args[0] in ("simulate", "sweep"):
        args += ["-o", str(out)]
    res = runner.invoke(app, args, env={"COLUMNS": "250"})
    text = res.output
    assert res.exit_code == code, text
    assert "Traceback" not in text and not (res.exception and not isinstance(res.exception, SystemExit)), text
    lines = [ln.strip("│ ╭╮─") .strip() for ln in text.splitlines() if ln.strip("│ ╭╮╰╯─")]
    if first is not None:
        assert lines[0] == first.replace("{d}", str(d)).replace("{{", "{").replace("}}", "}"), text
    if fragment is not None:
        assert any(fragment.replace("{d}", str(d)) in ln for ln in lines), text
    made = sorted(p for p in out.iterdir()) if out.exists() else []
    if folders == 0:
        assert made == [], made
    else:
        assert len(made) == 1 and not made[0].name.startswith("."), made
        statuses = _statuses(made[0])
        expected = folders[0] if isinstance(folders[0], list) else folders
        assert statuses == expected


ONE_BULLET = sorted(c for c in CASES if c.startswith(("msg-union-", "msg-key-of-", "msg-run-", "msg-steady-", "msg-sample-", "msg-dt-")))


@pytest.mark.parametrize("case", ONE_BULLET)
def test_one_bullet_per_field_path(runner, tmp_path, case):
    """One bad value is one bullet: a union's members, a misplaced key, a check across fields."""
    files, argv, *_ = CASES[case]
    d = tmp_path / "in"
    d.mkdir()
    _make(d, files)
    args = [a.replace("{d}", str(d)) for a in argv] + (["-o", str(tmp_path / "results")] if argv[0] in ("simulate", "sweep") else [])
    text = runner.invoke(app, args, env={"COLUMNS": "250"}).output
    bullets = [ln for ln in text.splitlines() if ln.lstrip().startswith("- ")]
    assert len(bullets) == 1, text


@pytest.mark.slow
def test_dev_stdin_pipe_is_refused_in_a_process(tmp_path):
    """/dev/stdin fed by a pipe is a FIFO: refused at once instead of read until EOF."""
    proc = subprocess.run([sys.executable, "-m", "wmrctl", "simulate", "/dev/stdin", "-o", str(tmp_path / "r")],
                          input="name: x\n", capture_output=True, text=True, timeout=60, cwd=ROOT,
                          env={**os.environ, "COLUMNS": "200"})
    assert proc.returncode == 2, proc.stderr
    assert proc.stderr.splitlines()[0] == CFG
    assert "/dev/stdin: is a FIFO (named pipe), not a regular file" in proc.stderr
    assert "Traceback" not in proc.stderr
    assert not (tmp_path / "r").exists()


@pytest.mark.slow
def test_alias_bomb_is_refused_in_bounded_memory(tmp_path):
    """The bomb is refused before it is built: under a 1.2 GB address-space limit (the
    interpreter and its libraries take about half of it), where building it would need far more."""
    cfg = tmp_path / "bomb.yaml"
    cfg.write_text(_bomb(12))  # 9^12 = 2.8e11 values once expanded
    code = ("import resource, sys; resource.setrlimit(resource.RLIMIT_AS, (1200 << 20, 1200 << 20))\n"
            "from wmrctl.cli import app\nsys.argv = ['wmrctl', 'validate', sys.argv[1]]\napp()")
    proc = subprocess.run([sys.executable, "-c", code, str(cfg)], capture_output=True, text=True, timeout=60, cwd=ROOT)
    assert proc.returncode == 2, proc.stderr
    assert "expands to more than 1,000,000 values through aliases" in proc.stderr
    assert "Traceback" not in proc.stderr and "MemoryError" not in proc.stderr


EXTREME_FIELDS = [
    "plant.M", "plant.r", "plant.Iw", "plant.Iv", "plant.L", "plant.k", "plant.c", "plant.k_scale", "plant.c_scale",
    "initial_state.v", "initial_state.phi", "initial_state.omega", "initial_state.x",
    "controller.k1", "controller.k2", "controller.k3", "controller.tau", "controller.m1", "controller.eta1",
    "controller.eta3", "controller.eps", "controller.rbf.sigma", "controller.rbf.centre_min", "controller.rbf.centre_max",
    "controller.theta1_hat0", "controller.k_hat0", "controller.observer.c1", "controller.observer.c2",
    "controller.observer.d_hat0", "controller.k_projection.k_min", "references.v.value", "references.phi.amplitude",
    "references.phi.omega", "disturbances.0.Fc", "disturbances.0.B", "disturbances.0.start", "simulation.divergence_limit",
]
EXTREMES = [5e-324, 1e-300, 1e-12, 1e12, 1e300, 1.7e308, -1e300, -1e-300, 0.0]


def test_extreme_values_end_as_an_error_or_an_honest_run():
    """Every field of the table at every extreme value, with the default and with the largest
    divergence limit: a config error naming the field, or
    a run that ends ok with finite metrics or diverged; never an exception or a numpy
    floating-point warning (warnings are errors here).  All valid cases run in one batch."""
    import math
    import warnings

    from wmrctl.engine.runner import run_scenarios
    from wmrctl.experiments.simulate import measure
    from wmrctl.scenario import loader, overrides
    from wmrctl.scenario.document import ConfigError, Document
    from wmrctl.scenario.schema import Scenario

    valid, refused = [], 0
    cases = [(k, v, lim) for k in EXTREME_FIELDS for v in EXTREMES for lim in (1e6, 1.7e308)]
    for i, (key, v, limit) in enumerate(cases):
        # with the largest divergence limit, the kernel's own stop does not hide the outputs
        data = {"name": f"x{i}", "controller": {"type": "nndsc-obs"}, "disturbances": [{"type": "friction"}],
                "references": {"v": {"type": "constant", "value": 1.0}, "phi": {"type": "sine"}},
                "simulation": {"duration": 0.2, "divergence_limit": limit}, "metrics": {"steady_state_start": 0.1}}
        overrides.set_path(data, key, v)
        try:
            valid.append(loader.validate(Document(None, data, {}), Scenario))
        except ConfigError as exc:
            refused += 1
            assert key.split(".")[-1] in exc.lines[0], (key, v, exc.lines)
    assert refused and valid
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        runs = run_scenarios(valid)
        measure(runs)
    for r in runs:
        assert r.outcome in ("ok", "diverged", "lost_tracking", "adaptation_collapsed"), r.label
        if r.outcome != "diverged":
            finite = [m for k, m in r.metrics.items() if not math.isnan(m)]
            assert all(math.isfinite(m) for m in finite), (r.label, r.metrics)
