"""The layers import one way: deck -> model -> engine -> io (docs/architecture.md)."""
import ast
import pathlib
import sys

import pytest

PKG = pathlib.Path(__file__).resolve().parent.parent / "sphdyna"


def imports(path):
    """Top-level module names and sphdyna submodules imported by one file."""
    tree = ast.parse(path.read_text())
    pkg = ".".join(path.relative_to(PKG.parent).with_suffix("").parts[:-1])
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out.update(a.name for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                base = pkg.split(".")[: len(pkg.split(".")) - node.level + 1]
                mod = ".".join(base + ([node.module] if node.module else []))
            else:
                mod = node.module
            out.add(mod)
    return out


def layer_imports(layer):
    files = sorted((PKG / layer).glob("*.py"))
    assert files
    return {f.name: imports(f) for f in files}


def offending(layer, forbidden):
    bad = []
    for name, mods in layer_imports(layer).items():
        for m in mods:
            if any(m == f or m.startswith(f + ".") for f in forbidden):
                bad.append(f"{layer}/{name} imports {m}")
    return bad


STDLIB = set(sys.stdlib_module_names)


def test_model_is_numpy_only():
    bad = []
    for name, mods in layer_imports("model").items():
        for m in mods:
            top = m.split(".")[0]
            if top in STDLIB or top == "numpy" or top == "__future__":
                continue
            if m.startswith("sphdyna.model"):
                continue
            bad.append(f"model/{name} imports {m}")
    assert not bad, bad


@pytest.mark.parametrize("layer, forbidden", [
    ("deck", ("numba", "sphdyna.engine", "sphdyna.io")),
    ("engine", ("sphdyna.deck", "sphdyna.io")),
    ("io", ("sphdyna.deck", "sphdyna.engine")),
])
def test_layer_does_not_import(layer, forbidden):
    assert not offending(layer, forbidden)
