"""The package's layering: every module imports only from its own layer or the ones below.

physics -> propulsion -> simulate -> config -> search -> design_flow -> results -> plots ->
explorer -> workflows -> cli; ``errors`` (the one-line ConfigError), ``data`` (the shipped
tables) and the package root are at the bottom. Imports inside functions count too.
"""
import ast
import sys
from pathlib import Path

import pytest

import vibroopt

LAYERS = ["", "errors", "data", "iotools", "physics", "propulsion", "simulate", "config", "search", "design_flow", "results",
          "plots", "explorer", "workflows", "cli"]
RANK = {name: i for i, name in enumerate(LAYERS)}
# leaves: the one-line error, tables, their readers, the formulas
RANK["errors"] = RANK["data"] = RANK["iotools"] = RANK["physics"] = 0
ROOT = Path(vibroopt.__file__).parent


def _modules():
    for path in sorted(ROOT.rglob("*.py")):
        rel = path.relative_to(ROOT).with_suffix("")
        parts = list(rel.parts)
        is_package = parts[-1] == "__init__"
        if is_package:
            parts = parts[:-1]
        yield path, parts, is_package


def _layer(parts):
    """The layer of a module given as its parts below ``vibroopt``."""
    return parts[0] if parts else ""


def _imported(tree, parts, is_package):
    """Parts (below ``vibroopt``) of every vibroopt module a module imports."""
    package = parts if is_package else parts[:-1]
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            for alias in node.names:
                name = alias.name.split(".")
                if name[0] == "vibroopt":
                    yield name[1:], node.lineno
        elif isinstance(node, ast.ImportFrom):
            if node.level == 0:
                name = (node.module or "").split(".")
                if name[0] != "vibroopt":
                    continue
                base = name[1:]
            else:
                up = node.level - 1
                base = package[: len(package) - up] if up else list(package)
                if node.module:
                    base = base + node.module.split(".")
            if base:
                yield base, node.lineno
            else:  # "from . import x" in the root: x is a layer (or a root attribute)
                for alias in node.names:
                    yield ([alias.name] if alias.name in RANK else []), node.lineno


def _violations():
    out = []
    for path, parts, is_package in _modules():
        mine = _layer(parts)
        if mine not in RANK:
            out.append(f"{path.relative_to(ROOT)}: module outside every layer ({mine!r}); add it to LAYERS")
            continue
        tree = ast.parse(path.read_text(encoding="utf-8"), filename=str(path))
        for target, line in _imported(tree, parts, is_package):
            theirs = _layer(target)
            if theirs not in RANK:
                out.append(f"{path.relative_to(ROOT)}:{line}: imports {'.'.join(target)}, outside every layer")
            elif RANK[theirs] > RANK[mine]:
                out.append(f"{path.relative_to(ROOT)}:{line}: {mine or 'vibroopt'} imports {'.'.join(target)} "
                           f"from the higher layer {theirs}")
    return out


def test_no_upward_import():
    assert _violations() == []


def test_the_walk_sees_an_upward_import(tmp_path, monkeypatch):
    # the checker itself: a physics module importing config must be reported
    fake = tmp_path / "vibroopt"
    (fake / "physics").mkdir(parents=True)
    (fake / "__init__.py").write_text("")
    (fake / "physics" / "__init__.py").write_text("")
    (fake / "physics" / "bad.py").write_text("def f():\n    from ..config import load_config\n")
    monkeypatch.setattr(sys.modules[__name__], "ROOT", fake)
    found = _violations()
    assert len(found) == 1 and "physics imports config from the higher layer config" in found[0]


@pytest.mark.parametrize("name", ["physics", "simulate", "config", "search", "design_flow", "workflows"])
def test_each_layer_exists(name):
    assert (ROOT / name).is_dir()
