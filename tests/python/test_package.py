"""The package: its type stubs describe exactly what the module has, and `cmake --install`
puts an importable package into site-packages."""
import ast
import inspect
import os
import subprocess
import sys
from pathlib import Path

import pytest

import voxroad
from voxroad import _voxroad

STUB = Path(_voxroad.__file__).with_name("_voxroad.pyi")


def stub_names():
    """Top-level names, and each class's members, of the stub file."""
    tree = ast.parse(STUB.read_text())
    names, members = set(), {}
    for node in tree.body:
        if isinstance(node, (ast.FunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.AnnAssign, ast.Assign)):
            target = node.target if isinstance(node, ast.AnnAssign) else node.targets[0]
            names.add(target.id)
        if isinstance(node, ast.ClassDef):
            members[node.name] = {
                n.name for n in node.body if isinstance(n, ast.FunctionDef)
            }
    return names, members


def public(names):
    return {n for n in names if not n.startswith("_") or n in ("__len__", "__bool__")}


def test_stubs_list_every_public_name_and_member():
    names, members = stub_names()
    module_names = public(dir(_voxroad)) | {"__version__"}
    assert module_names <= names, module_names - names
    assert set(voxroad.__all__) <= names
    for cls in (voxroad.OccupancyGrid, voxroad.Roadmap, voxroad.PlanResult, voxroad.Corridor):
        actual = public(n for n, _ in inspect.getmembers(cls)) - public(dir(object))
        assert actual == members[cls.__name__], (cls.__name__, actual ^ members[cls.__name__])


def test_stub_defaults_are_the_modules():
    tree = ast.parse(STUB.read_text())
    functions = {n.name: n for n in tree.body if isinstance(n, ast.FunctionDef)}
    for name in ("build_roadmap", "read_map"):
        args = functions[name].args
        stub = {a.arg: ast.literal_eval(d) for a, d in zip(args.kwonlyargs, args.kw_defaults)}
        signature = getattr(voxroad, name).__doc__.splitlines()[0]
        for keyword, value in stub.items():
            assert f"{keyword}: " in signature, keyword
            shown = signature.split(f"{keyword}: ", 1)[1].split(" = ", 1)[1].split(",")[0]
            shown = shown.rstrip(")").split(")")[0]
            assert repr(value) == shown or str(value) == shown, (name, keyword, value, shown)


def test_install_puts_an_importable_package(tmp_path):
    build_dir = Path(_voxroad.__file__).parents[2]
    if not (build_dir / "CMakeCache.txt").exists():
        pytest.skip("not run from a build tree")
    prefix = tmp_path / "prefix"
    subprocess.run(
        ["cmake", "--install", str(build_dir), "--prefix", str(prefix), "--component",
         "Unspecified"],
        check=True, capture_output=True,
    )
    cache = (build_dir / "CMakeCache.txt").read_text()
    relative = cache.split("VOXROAD_PYTHON_INSTALL_DIR:PATH=", 1)[1].splitlines()[0]
    site = str(prefix / relative)
    env = dict(os.environ, PYTHONPATH=site, PYTHONDONTWRITEBYTECODE="1")
    out = subprocess.run(
        [sys.executable, "-c", "import voxroad; print(voxroad.__file__, voxroad.forest_map().shape)"],
        check=True, capture_output=True, text=True, env=env, cwd=tmp_path,
    ).stdout
    assert out.startswith(site) and out.strip().endswith(" (167, 40, 40)"), out
    assert (Path(site) / "voxroad" / "_voxroad.pyi").exists()
    assert (Path(site) / "voxroad" / "py.typed").exists()
