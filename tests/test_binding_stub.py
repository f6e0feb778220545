"""The type stub of the binding (python/granrust/_core.pyi) names exactly what the compiled
module provides, so editors and type checkers see the real API."""
from __future__ import annotations

import ast
from pathlib import Path

import granrust
from granrust import _core

STUB = Path(granrust.__file__).with_name("_core.pyi")


def _stub_names() -> tuple[set[str], set[str]]:
    tree = ast.parse(STUB.read_text())
    module, system = set(), set()
    for node in tree.body:
        if isinstance(node, ast.FunctionDef):
            module.add(node.name)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            module.add(node.target.id)
        elif isinstance(node, ast.ClassDef) and node.name == "System":
            for item in node.body:
                if isinstance(item, ast.FunctionDef) and not item.name.startswith("__"):
                    system.add(item.name)
                elif isinstance(item, ast.AnnAssign) and isinstance(item.target, ast.Name):
                    system.add(item.target.id)
    return module, system


def test_stub_matches_the_compiled_module() -> None:
    module, system = _stub_names()
    assert {n for n in module if not hasattr(_core, n)} == set()
    runtime = {n for n in dir(_core.System) if not n.startswith("_")}
    assert system == runtime


def test_stub_signatures_pass_mypy_stubtest() -> None:
    """mypy's stubtest compares every signature and default of the stub with the compiled
    module (names, parameters, defaults, final class)."""
    import subprocess
    import sys
    import tempfile

    # Run away from the source tree (the installed module is what is checked; the cache lands there).
    with tempfile.TemporaryDirectory() as here:
        result = subprocess.run([sys.executable, "-m", "mypy.stubtest", "granrust._core"], capture_output=True,
                                text=True, cwd=here)
    assert result.returncode == 0, result.stdout + result.stderr
