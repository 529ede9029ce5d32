"""The shipped type stubs describe the native module: every public name of ``trajscale._core``
is declared in ``_core.pyi`` and every declared name exists, with the same methods."""

import ast
from pathlib import Path

import trajscale
from trajscale import _core

STUB = Path(trajscale.__file__).with_name("_core.pyi")


def declared():
    tree = ast.parse(STUB.read_text())
    names, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.ClassDef, ast.FunctionDef)):
            names.add(node.name)
        if isinstance(node, ast.ClassDef):
            inherited = set().union(*(members.get(b.id, set()) for b in node.bases if isinstance(b, ast.Name)))
            own = {n.name for n in node.body if isinstance(n, ast.FunctionDef) and not n.name.startswith("_")}
            members[node.name] = own | inherited
        if isinstance(node, (ast.AnnAssign, ast.Assign)):
            target = node.target if isinstance(node, ast.AnnAssign) else node.targets[0]
            names.add(target.id)
    return names, members


def test_stubs_cover_the_native_module_and_nothing_else():
    names, members = declared()
    runtime = {n for n in dir(_core) if not n.startswith("_")}
    helpers = {"Array", "ArrayLike", "PathLike", "Policy"}  # typing aliases of the stub
    assert runtime - names == set(), "missing from _core.pyi"
    assert names - helpers - runtime == set(), "declared but not in _core"
    for cls, methods in members.items():
        if cls in helpers:
            continue
        public = {m for m in dir(getattr(_core, cls)) if not m.startswith("_")}
        assert methods - public == set(), f"{cls}: declared but missing"
        assert public - methods - {"args", "with_traceback", "add_note", "field"} == set(), f"{cls}: not declared"


def test_package_is_typed():
    assert STUB.with_name("py.typed").is_file()
