"""The type stub of the binding (python/granrust/_core.pyi) names exactly what the compiled
module provides, so editors and type checkers see the real API."""
from __future__ import annotations

import ast
import platform
from pathlib import Path

import pytest

import granrust
from granrust import _core

STUB = Path(granrust.__file__).with_name("_core.pyi")


def _stub_names() -> tuple[set[str], dict[str, set[str]]]:
    """The module-level names of the stub, and the public members of each of its classes."""
    tree = ast.parse(STUB.read_text())
    module, classes = set(), {}
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            module.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            module.add(node.target.id)
        elif isinstance(node, ast.ClassDef):
            module.add(node.name)
            members = classes.setdefault(node.name, set())
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("__"):
                    members.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    members.add(item.target.id)
    return module, classes


def test_stub_matches_the_compiled_module() -> None:
    module, classes = _stub_names()
    assert {n for n in module if not hasattr(_core, n)} == set()
    compiled = {n for n in dir(_core) if isinstance(getattr(_core, n), type) and not n.startswith("_")}
    assert set(classes) == compiled
    for name, members in classes.items():
        runtime = {n for n in dir(getattr(_core, name)) if not n.startswith("_")}
        assert members == runtime, name


def test_stub_signatures_pass_mypy_stubtest() -> None:
    """mypy's stubtest compares every signature and default of the stub with the compiled
    module (names, parameters, defaults, final class)."""
    import subprocess
    import sys
    import tempfile

    # Run away from the source tree (the cache lands there), on the granrust this test imports.
    import os

    env = {**os.environ, "PYTHONPATH": str(Path(granrust.__file__).resolve().parent.parent)}
    with tempfile.TemporaryDirectory() as here:
        result = subprocess.run([sys.executable, "-m", "mypy.stubtest", "granrust._core"], capture_output=True,
                                text=True, cwd=here, env=env)
    assert result.returncode == 0, result.stdout + result.stderr


@pytest.mark.skipif(platform.machine() != "x86_64", reason="x86-64-v3 is a level of x86-64")
def test_the_kernel_is_built_for_x86_64_v3():
    """.cargo/config.toml builds the kernel for x86-64-v3, the build benches/README.md times;
    an install that missed it would run 5-8 % slower and not say so."""
    assert {"avx", "avx2", "fma", "bmi2"} <= set(_core.target_features)
