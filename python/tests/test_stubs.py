"""The type stubs (_opspace.pyi) list everything the compiled module has, so that help() and an
editor's completion see the whole API; a name added to the bindings without its stub fails."""
import ast
import inspect
from pathlib import Path

import opspace
from opspace import _opspace

STUB = Path(opspace.__file__).resolve().parent / "_opspace.pyi"


def stub_names():
    tree = ast.parse(STUB.read_text())
    top, own, bases = set(), {}, {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            top.add(node.name)
            own[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)} | \
                {n.target.id for n in node.body if isinstance(n, ast.AnnAssign)}
            bases[node.name] = [b.id for b in node.bases if isinstance(b, ast.Name)]
        elif isinstance(node, ast.FunctionDef):
            top.add(node.name)
        elif isinstance(node, ast.Assign) and isinstance(node.value, ast.Name):  # an alias: X = Y
            for target in node.targets:
                top.add(target.id)
                own[target.id] = own.get(node.value.id, set())
                bases[target.id] = bases.get(node.value.id, [])

    def members(name):  # a stub class's members with those of its stub bases
        return own.get(name, set()).union(*[members(b) for b in bases.get(name, [])])
    return top, {name: members(name) for name in own}


def public(obj):
    return {n for n in dir(obj) if not n.startswith("_")}


def test_every_binding_has_a_stub():
    top, members = stub_names()
    module_names = {n for n in public(_opspace) if not inspect.ismodule(getattr(_opspace, n))}
    assert module_names - top == set(), "names without a stub"
    assert top - module_names == set(), "stubs of names the module does not have"
    for name in module_names:
        cls = getattr(_opspace, name)
        if not isinstance(cls, type) or issubclass(cls, BaseException):
            continue
        own = public(cls) - public(object)
        assert own - members[name] == set(), f"{name}: members without a stub"


def test_every_binding_has_a_docstring():
    for name in public(_opspace):
        obj = getattr(_opspace, name)
        if callable(obj) and not (isinstance(obj, type) and issubclass(obj, BaseException)):
            assert obj.__doc__, name
