"""Every resource limit of the input side (docs/reliability.md, section Input), each checked
before the resource is spent."""
from __future__ import annotations

# --- YAML input (scenario/loader.py) ------------------------------------------------
MAX_YAML_BYTES = 4 * 1024 * 1024
"""Largest config file read (bytes).  The largest config in the project is a few kB;
4 MiB leaves room for long inline sweeps and expectations of thousands of jobs."""

MAX_YAML_DEPTH = 32
"""Deepest nesting of mappings and lists.  The schema itself is at most 5 deep."""

MAX_YAML_NODES = 1_000_000
"""Most YAML nodes in one document *after* alias expansion (each use of an alias counts
the whole tree it points to).  Stops alias-expansion bombs ("billion laughs") before
they are built: a few hundred bytes that would otherwise expand to gigabytes."""

# --- sweeps (scenario/sweep.py, scenario/axes.py) -------------------------------------
MAX_JOBS_WITHOUT_YES = 100_000
"""More jobs than this need ``--yes`` (a dry run counts any size)."""

MAX_AXIS_VALUES = 2 ** 53
"""Most values of one ``linspace``/``range`` axis: every index is then exact as a float."""

MAX_RANDOM_SAMPLES = 10_000_000
"""Most samples of a ``random`` axis: its values are drawn at once from the seed
(8 bytes per sample and parameter, 80 MB per parameter at the limit)."""

EXPAND_WINDOW = 4096
"""Jobs expanded, packed and in flight at a time in a sweep: the sweep's memory holds one
window of scenarios and arrays, whatever the job count.  Sweeps up to this size are
expanded once and kept."""
