"""The layers of ARCHITECTURE.md, enforced: the core knows nothing of what sits above it.

The core is what ``import thzuur_lib`` reaches (model, bounds, blocks,
algorithms); the run cache's source hash covers exactly it.  Experiments
(``thzuur_lib/reproduce/``), the bounds (``thzuur_lib/optimality/``), presentation (``thzuur_lib/presentation/``),
the command line (``thzuur_lib/cli/``) and the project tools (``tools/``)
sit above it.
"""
from __future__ import annotations

import ast
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from setups import ROOT

from thzuur_lib.reproduce import cache as RC

PKG = ROOT / "thzuur_lib"
LAYERS = ("optimality", "reproduce", "presentation", "cli")  # the subpackages above the core
#: What the issue names as the core, all of which the hash must cover.
CORE = ["params", "channel", "geometry", "rates", "bounds", "power", "metrics", "constraints",
        "design", "initial", "solver", "blocks", "bcd", "schemes", "subproblems/__init__",
        "subproblems/p1_schedule_power", "subproblems/p2_relay_power",
        "subproblems/p3_jamming_power", "subproblems/p4_trajectory"]


def _core_files() -> list:
    return [p.relative_to(PKG).with_suffix("").as_posix() for p in RC.core_modules()]


def _imports(path: Path) -> set:
    """Absolute names of every module that ``path`` imports (function bodies too)."""
    package = ["thzuur_lib", *path.relative_to(PKG).parent.parts]
    out = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.Import):
            out |= {a.name for a in node.names}
        elif isinstance(node, ast.ImportFrom):
            base = package[:len(package) - node.level + 1] if node.level else []
            mod = ".".join(base + ([node.module] if node.module else []))
            out |= {mod} | {f"{mod}.{a.name}" for a in node.names}
    return out


def test_the_core_is_what_import_thzuur_lib_reaches():
    core = _core_files()
    assert set(CORE) <= set(core), sorted(set(CORE) - set(core))
    assert not [m for m in core if m.split("/")[0] in LAYERS]
    code = ("import thzuur_lib, sys; "
            "print(' '.join(sorted(m for m in sys.modules if m.startswith('thzuur_lib'))))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    loaded = out.stdout.split()
    for bad in ("cli", "optimality", "reproduce", "presentation", "widgets", "browsercheck",
                "plotting"):
        assert not [m for m in loaded if bad in m.split(".")], (bad, loaded)
    statically = {("thzuur_lib." + m.replace("/", ".")).removesuffix(".__init__") for m in core}
    assert set(loaded) <= statically | {"thzuur_lib"}, set(loaded) - statically


def test_no_core_module_imports_a_layer_above_or_a_tool():
    above = tuple(f"thzuur_lib.{layer}" for layer in LAYERS)
    for path in RC.core_modules():
        names = _imports(path)
        bad = sorted(n for n in names if n.startswith(above) or n.split(".")[0] in
                     ("matplotlib", "ipywidgets", "IPython", "playwright", "tools"))
        assert not bad, f"{path.relative_to(PKG)} imports {bad}"


def test_experiments_import_no_layer_above_them():
    """reproduce/ sits under presentation/ and cli/: none of its imports runs up the layers
    (Fig. 3's top view lives in reproduce/style, which presentation/plotting re-exports)."""
    above = ("thzuur_lib.presentation", "thzuur_lib.cli")
    for path in (PKG / "reproduce").rglob("*.py"):
        bad = sorted(n for n in _imports(path) if n.startswith(above))
        assert not bad, f"{path.relative_to(PKG)} imports {bad}"


def test_the_bounds_use_the_core_only():
    """optimality/ sits beside reproduce/: it imports no experiment, figure or command line."""
    above = ("thzuur_lib.reproduce", "thzuur_lib.presentation", "thzuur_lib.cli")
    for path in (PKG / "optimality").rglob("*.py"):
        bad = sorted(n for n in _imports(path) if n.startswith(above)
                     or n.split(".")[0] in ("matplotlib", "ipywidgets", "IPython"))
        assert not bad, f"{path.relative_to(PKG)} imports {bad}"


def test_experiments_and_cli_do_not_import_the_tools():
    for path in PKG.rglob("*.py"):
        assert not [n for n in _imports(path) if n.split(".")[0] in ("tools", "playwright")], path
    assert not (PKG / "browsercheck.py").exists() and (ROOT / "tools" / "browsercheck.py").exists()


def test_source_hash_covers_the_core_and_nothing_else(tmp_path, monkeypatch):
    copy = tmp_path / "thzuur_lib"
    shutil.copytree(PKG, copy, ignore=shutil.ignore_patterns("__pycache__"))

    def hash_of_copy() -> str:
        RC.source_hash.cache_clear()
        try:
            return RC.source_hash()
        finally:
            RC.source_hash.cache_clear()

    monkeypatch.setattr(RC, "_PACKAGE", copy)
    h0 = hash_of_copy()
    for layer_file in ("presentation/widgets.py", "reproduce/figures.py", "cli/__init__.py"):
        with (copy / layer_file).open("a") as fh:
            fh.write("\n# a presentation or experiment change\n")
        assert hash_of_copy() == h0, layer_file
    for core_file in ("metrics.py", "subproblems/p4_trajectory.py", "bcd.py"):
        text = (copy / core_file).read_text()
        (copy / core_file).write_text(text + "\n# a core change\n")
        assert hash_of_copy() != h0, core_file
        (copy / core_file).write_text(text)
    assert hash_of_copy() == h0


@pytest.mark.parametrize("path", sorted(PKG.rglob("*.py")), ids=lambda p: str(p.relative_to(PKG)))
def test_modules_are_small(path):
    n = len(path.read_text().splitlines())
    limit = 400 if path.parent.name == "reproduce" else 600
    assert n <= limit, f"{path.relative_to(PKG)} has {n} lines (at most {limit})"
