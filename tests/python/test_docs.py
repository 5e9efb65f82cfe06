"""Docstrings on every public name and the type stubs in step with the module."""

import ast
import inspect
import pydoc
from pathlib import Path

import pytest

import nlocsm
import nlocsm._nlocsm as ext

STUB = Path(nlocsm.__file__).with_name("_nlocsm.pyi")
CLASSES = [getattr(nlocsm, n) for n in nlocsm.__all__ if inspect.isclass(getattr(nlocsm, n))]
FUNCTIONS = [getattr(nlocsm, n) for n in nlocsm.__all__ if callable(getattr(nlocsm, n))
             and not inspect.isclass(getattr(nlocsm, n))]


def public_members(cls):
    """Names defined by the binding itself (not inherited from object or pybind11's bases)."""
    own = {n for n in vars(cls) if not n.startswith("_")}
    if hasattr(cls, "__members__"):  # enums: the values and pybind11's helpers are not ours
        own -= set(cls.__members__) | {"name", "value"}
    return sorted(own)


def test_all_matches_the_extension():
    public = {n for n in dir(ext) if not n.startswith("_")} | {"__version__"}
    assert set(nlocsm.__all__) == public
    assert nlocsm.__version__.count(".") == 2


@pytest.mark.parametrize("obj", CLASSES + FUNCTIONS, ids=lambda o: o.__name__)
def test_every_public_name_has_a_docstring(obj):
    assert obj.__doc__ and len(obj.__doc__.strip()) > 20, obj
    if inspect.isclass(obj):
        for name in public_members(obj):
            assert getattr(obj, name).__doc__, f"{obj.__name__}.{name} has no docstring"
        for value in getattr(obj, "__members__", {}):
            assert value in obj.__doc__, f"{obj.__name__}.{value} is not described"


def test_help_explains_the_matcher_and_its_arguments():
    text = pydoc.render_doc(nlocsm.ScanMatcher, renderer=pydoc.plaintext)
    for words in ["Matches 2D scans against a Grid", "GIL is released", "match(self", "points",
                  "initial", "(N, 2) float64 or float32", "match_batch(self", "scans", "initials",
                  "(M, 3) array", "set_window", "ValueError", "no_points"]:
        assert words in text, words
    grid_help = pydoc.render_doc(nlocsm.Grid, renderer=pydoc.plaintext)
    assert "row 0 is the BOTTOM row" in grid_help and "flipud" in grid_help
    assert "range_max" in nlocsm.points_from_ranges.__doc__
    assert "flipud" in nlocsm.__doc__


def stub_tree():
    return ast.parse(STUB.read_text())


def test_stubs_name_every_public_function_and_class():
    tree = stub_tree()
    stub_names = {n.name for n in tree.body if isinstance(n, (ast.ClassDef, ast.FunctionDef))}
    stub_names |= {t.id for n in tree.body if isinstance(n, ast.AnnAssign)
                   for t in [n.target] if isinstance(t, ast.Name)}
    assert {n for n in nlocsm.__all__} <= stub_names
    assert {n for n in stub_names if not n.startswith("_")} <= set(nlocsm.__all__)


@pytest.mark.parametrize("cls", CLASSES, ids=lambda c: c.__name__)
def test_stubs_list_every_member(cls):
    node = next(n for n in stub_tree().body if isinstance(n, ast.ClassDef) and n.name == cls.__name__)
    stubbed = set()
    for item in node.body:
        if isinstance(item, ast.FunctionDef):
            stubbed.add(item.name)
        elif isinstance(item, ast.AnnAssign):
            stubbed.add(item.target.id)
        elif isinstance(item, ast.Assign):
            stubbed |= {t.id for t in item.targets}
    expected = set(public_members(cls)) | set(getattr(cls, "__members__", {}))
    assert expected <= stubbed, expected - stubbed
    assert {n for n in stubbed if not n.startswith("_")} <= expected | {"value", "name"}


def test_stub_signatures_name_the_real_arguments():
    # pybind11 puts the C++ signature in the first docstring line: the argument names there
    # must be the stub's.
    tree = stub_tree()
    funcs = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    classes = {n.name: {f.name: f for f in n.body if isinstance(f, ast.FunctionDef)}
               for n in tree.body if isinstance(n, ast.ClassDef)}
    checked = 0
    for qual, stub in [(f, funcs[f]) for f in funcs] + \
            [(f"{c}.{m}", classes[c][m]) for c in classes for m in classes[c]
             if not m.startswith("_") or m == "__init__"]:
        obj = nlocsm
        for part in qual.split("."):
            obj = getattr(obj, part)
        first = (obj.__doc__ or "").splitlines()[0]
        if "**kwargs" in first:  # the keyword-only field constructors
            continue
        args = [a.arg for a in stub.args.args + stub.args.kwonlyargs if a.arg != "self"]
        for a in args:
            assert f"{a}:" in first, (qual, a, first)
        checked += 1
    assert checked > 20
