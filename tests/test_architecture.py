"""The package's tree is its architecture: folders in the order of the data path, no import against it, no circles.

Each folder of fwjsb/ has a rank (LAYERS, the order docs/api.md and fwjsb/__init__.py describe); a module may import
modules of its own folder or of folders ranked before it, never after. Every import counts, also those inside
functions (a lazy import is still a dependency). Development tools and test-only code do not ship (tools/ and
tests/support/ sit outside the package; a built wheel holds neither).
"""

from __future__ import annotations

import ast
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "fwjsb"
# the vocabulary, the airplane, its inner loops, the plants, what it measures, what decides, how a flight is judged,
# what a user writes, one flight, what it leaves, many flights, environments for learned policies, the face,
# the pytest plugin, the command line
LAYERS = ("core", "airframe", "inner", "plants", "sensors", "control", "evaluation", "scenario", "flight", "outputs",
          "studies", "envs", "api", "testing", "cli")


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def _imports(path: Path) -> set[str]:
    """The fwjsb modules a file imports (a `from fwjsb.x import y` names fwjsb.x.y when y is a module)."""
    found = set()
    for node in ast.walk(ast.parse(path.read_text())):
        if isinstance(node, ast.ImportFrom) and node.level == 0 and (node.module or "").startswith("fwjsb"):
            for alias in node.names:
                sub = f"{node.module}.{alias.name}"
                found.add(sub if sub in MODULES else node.module)
        elif isinstance(node, ast.Import):
            found.update(a.name for a in node.names if a.name.startswith("fwjsb"))
    return found


MODULES = {_module_name(p): p for p in PACKAGE.rglob("*.py")}
GRAPH = {name: _imports(path) - {name} for name, path in MODULES.items()}


def _layer(module: str) -> int | None:
    parts = module.split(".")
    return LAYERS.index(parts[1]) if len(parts) > 1 and parts[1] in LAYERS else None


def test_every_folder_of_the_package_has_a_layer():
    folders = {p.name for p in PACKAGE.iterdir() if p.is_dir() and (p / "__init__.py").exists()}
    modules = {p.stem for p in PACKAGE.glob("*.py") if p.stem != "__init__"}
    assert folders | modules == set(LAYERS), "a folder or module outside LAYERS: give it its place in the data path"


def test_no_module_imports_a_later_layer():
    against = [f"{m} imports {d}" for m, deps in GRAPH.items() for d in deps
               if _layer(m) is not None and _layer(d) is not None and _layer(d) > _layer(m)]
    assert not against, "imports against the data path:\n" + "\n".join(sorted(against))


def test_no_import_circles():
    # Tarjan's strongly connected components over every import, lazy ones included
    index, low, stack, on, circles, counter = {}, {}, [], set(), [], [0]

    def visit(v):
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in GRAPH.get(v, ()):
            if w not in MODULES:
                continue
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            component = []
            while True:
                w = stack.pop()
                on.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                circles.append(sorted(component))

    sys.setrecursionlimit(10_000)
    for v in MODULES:
        if v not in index:
            visit(v)
    assert not circles, f"import circles: {circles}"


def test_importing_the_package_is_light():
    """`import fwjsb` (and the console script's first module) must not pull in pandas or JSBSim: the face is
    resolved on first use, so the signal handlers of fwjsb.cli.entry are installed before anything heavy."""
    code = ("import sys, fwjsb, fwjsb.cli.entry; "
            "print(sorted(m for m in ('pandas', 'jsbsim', 'numpy') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.strip()
    assert out == "[]", out


def test_the_wheel_ships_no_development_tools_or_test_code(tmp_path):
    pytest.importorskip("setuptools")
    r = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                        str(tmp_path), str(ROOT)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr[-2000:]
    (wheel,) = tmp_path.glob("fwjsb-*.whl")
    names = zipfile.ZipFile(wheel).namelist()
    assert not [n for n in names if n.startswith(("tools/", "tests/", "fwjsb/tools/")) or "fuzz" in n], names
    assert "fwjsb/scenarios/paper-circle.yaml" in names and "fwjsb/aircraft/uav3kg/uav3kg.xml" in names
    assert "fwjsb/flight/loop.py" in names and "fwjsb/testing/pytest_plugin.py" in names
