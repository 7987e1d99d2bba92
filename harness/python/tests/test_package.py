"""The package: the type stubs describe the module as it is, every public name has a
docstring, and the wheel builds (through pyproject.toml, as `pip install` builds it),
installs and runs."""

import ast
import inspect
import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest
import sss_hybrid
from sss_hybrid import _native

from conftest import REPO

PACKAGE = REPO / "harness" / "python"
STUB = PACKAGE / "python" / "sss_hybrid" / "_native.pyi"


def stub_tree():
    return ast.parse(STUB.read_text())


def stub_functions(body):
    """name -> the parameter names of its (first) definition."""
    out = {}
    for node in body:
        if isinstance(node, ast.FunctionDef) and node.name not in out:
            a = node.args
            names = [x.arg for x in a.posonlyargs + a.args + a.kwonlyargs]
            out[node.name] = [n for n in names if n != "self"]
    return out


def public(names):
    return {n for n in names if not n.startswith("_") or n == "__version__"}


def test_the_stub_names_what_the_module_has():
    tree = stub_tree()
    stubbed = set(stub_functions(tree.body))
    stubbed |= {n.name for n in tree.body if isinstance(n, ast.ClassDef)}
    stubbed |= {n.target.id for n in tree.body if isinstance(n, ast.AnnAssign)}
    runtime = public(dir(_native))
    assert runtime == stubbed
    assert set(sss_hybrid.__all__) == runtime


def test_the_stub_has_every_parameter_and_method():
    tree = stub_tree()
    for name, params in stub_functions(tree.body).items():
        runtime = inspect.signature(getattr(_native, name))
        assert list(runtime.parameters) == params, name
    for cls in (n for n in tree.body if isinstance(n, ast.ClassDef)):
        runtime_cls = getattr(_native, cls.name)
        methods = stub_functions(cls.body)
        runtime_names = public(vars(runtime_cls)) - {"__version__"}
        assert runtime_names == public(methods) - {"__version__"}, cls.name
        for name, params in methods.items():
            if name.startswith("__"):
                continue
            member = inspect.getattr_static(runtime_cls, name)
            if type(member).__name__ == "getset_descriptor":
                continue  # a property: its name is checked above
            if isinstance(member, staticmethod):
                member = member.__func__
            got = [p for p in inspect.signature(member).parameters if p != "self"]
            assert got == params, f"{cls.name}.{name}: {got} != {params}"


def test_every_public_name_has_a_docstring():
    for name in public(dir(_native)) - {"__version__", "CHUNK_PHOTONS", "PASS_SPP"}:
        obj = getattr(_native, name)
        assert obj.__doc__ and len(obj.__doc__) > 20, name
        if inspect.isclass(obj):
            for member, value in vars(obj).items():
                if not member.startswith("_"):
                    assert getattr(value, "__doc__", None), f"{name}.{member}"


def test_the_package_is_typed():
    assert (Path(sss_hybrid.__file__).parent / "py.typed").is_file()
    assert (Path(sss_hybrid.__file__).parent / "_native.pyi").is_file()


@pytest.mark.slow
def test_the_wheel_builds_installs_and_runs(tmp_path):
    """`pip wheel` through pyproject.toml and maturin's build backend, in the dev profile so
    that a warm cargo cache makes it quick (`pip install` builds the release profile)."""
    # maturin's build backend runs the maturin on PATH: this environment's.
    path = os.pathsep.join([str(Path(sys.executable).parent), os.environ.get("PATH", "")])
    env = dict(os.environ, MATURIN_PEP517_ARGS="--profile dev", PATH=path)
    subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "--no-build-isolation", "-q",
         "-w", str(tmp_path / "wheels"), str(PACKAGE)],
        check=True, env=env, cwd=REPO,
    )
    (wheel,) = (tmp_path / "wheels").glob("*.whl")
    assert wheel.name.startswith("sss_hybrid-") and "-cp39-abi3-" in wheel.name
    names = set(zipfile.ZipFile(wheel).namelist())
    for member in ["__init__.py", "_native.pyi", "py.typed"]:
        assert f"sss_hybrid/{member}" in names
    assert any(n.startswith("sss_hybrid/_native.") and n.endswith((".so", ".pyd")) for n in names)
    metadata = next(n for n in names if n.endswith(".dist-info/METADATA"))
    text = zipfile.ZipFile(wheel).read(metadata).decode()
    assert "Name: sss-hybrid" in text and "Requires-Python: >=3.9" in text
    site = tmp_path / "site"
    subprocess.run(
        [sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--target", str(site), str(wheel)],
        check=True,
    )
    code = "import sss_hybrid as s; r = s.slab('hybrid', photons=5000, seed=2); print(s.__file__, r.to_json())"
    out = subprocess.run(
        [sys.executable, "-c", code], check=True, capture_output=True, text=True,
        env=dict(os.environ, PYTHONPATH=str(site)), cwd=tmp_path,
    ).stdout
    where, text = out.split(" ", 1)
    assert where.startswith(str(site))
    here = sss_hybrid.slab("hybrid", photons=5000, seed=2)
    import json

    got = json.loads(text)
    assert {k: v for k, v in got.items() if k != "seconds"} == {
        k: v for k, v in here.to_dict().items() if k != "seconds"
    }
