"""The type stubs name the same parameters, in the same order and kinds, as the functions."""

import ast
import inspect

import biotrack
from conftest import SOURCE


def stub_names(fn):
    a = fn.args
    return [x.arg for x in a.posonlyargs + a.args] + ["*"] + [x.arg for x in a.kwonlyargs]


def runtime_names(f):
    ps = inspect.signature(f).parameters.values()
    return ([p.name for p in ps if p.kind == p.POSITIONAL_OR_KEYWORD] + ["*"] +
            [p.name for p in ps if p.kind == p.KEYWORD_ONLY])


def test_the_stubs_match_the_functions():
    tree = ast.parse((SOURCE / "python/biotrack/__init__.pyi").read_text())
    checked = 0
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            assert stub_names(node) == runtime_names(getattr(biotrack, node.name)), node.name
            checked += 1
        elif isinstance(node, ast.ClassDef):
            for f in node.body:
                if isinstance(f, ast.FunctionDef) and not f.decorator_list:
                    cls = getattr(biotrack, node.name)
                    assert stub_names(f) == runtime_names(getattr(cls, f.name)), f.name
                    checked += 1
    assert checked >= 9
    for name in biotrack.__all__:
        assert f"{name}" in (SOURCE / "python/biotrack/__init__.pyi").read_text(), name
