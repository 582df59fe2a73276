"""The package's imports run one way: every module imports only lower layers (or its own
sub-package), never ``posemotion`` itself, and no chain of imports comes back to its start.

Imports are read from the source (``ast``), including the ones inside functions, so a lazy
import cannot hide a circle."""

from __future__ import annotations

import ast
from pathlib import Path
from typing import Dict, List, Set, Tuple

import posemotion

#: Layer of each top-level part of the package; a module may import a lower layer, or
#: modules of its own sub-package.
LAYERS = {
    "_core": 0,
    "_util": 0,
    "_distributed": 0,
    "geometry": 1,
    "io": 1,
    "icp": 2,
    "linemod": 2,
    "motion": 2,
    "render": 2,
    "arm": 3,
    "pose": 3,
    "training": 3,
    "calibration": 4,
    "evaluation": 4,
    "experiments": 4,
    "app": 5,
    "": 6,  # posemotion/__init__.py: the facade
    "__main__": 6,
}


def module_files(root: Path, package: str) -> Dict[str, Path]:
    """{dotted module name: file} of every Python module below ``root`` (a package folder)."""
    out = {}
    for f in sorted(root.rglob("*.py")):
        parts = list(f.relative_to(root).with_suffix("").parts)
        if parts[-1] == "__init__":
            parts = parts[:-1]
        out[".".join([package, *parts])] = f
    for f in root.glob("_core*"):
        out[f"{package}._core"] = f
    return out


def imports_of(name: str, path: Path, modules: Dict[str, Path], package: str) -> List[Tuple[str, int]]:
    """(imported module, line) of every import in ``path`` that targets the package."""
    is_pkg = path.name == "__init__.py"
    base = name.split(".") if is_pkg else name.split(".")[:-1]
    out = []
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            out += [(a.name, node.lineno) for a in node.names if a.name.split(".")[0] == package]
        elif isinstance(node, ast.ImportFrom):
            if node.level:
                anchor = base[: len(base) - node.level + 1]
                target = ".".join(anchor + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            if target.split(".")[0] != package:
                continue
            for a in node.names:
                sub = f"{target}.{a.name}"
                out.append((sub if sub in modules else target, node.lineno))
    return out


def layer_of(module: str, package: str) -> Tuple[int, str]:
    parts = module.split(".")[1:]
    top = parts[0] if parts else ""
    return LAYERS[top], top


def check_package(root: Path, package: str) -> List[str]:
    """Every violation of the rules in the module doc, as readable lines."""
    modules = module_files(root, package)
    problems: List[str] = []
    graph: Dict[str, Set[str]] = {m: set() for m in modules}
    for name, path in modules.items():
        if path.suffix != ".py":
            continue
        src_layer, src_top = layer_of(name, package)
        for target, line in imports_of(name, path, modules, package):
            where = f"{path.relative_to(root)}:{line}"
            if target == package and name != package:
                problems.append(f"{where}: {name} imports {package} itself (the facade)")
                continue
            if target not in modules:
                problems.append(f"{where}: {name} imports {target}, which is not a module of the package")
                continue
            graph[name].add(target)
            dst_layer, dst_top = layer_of(target, package)
            if dst_layer > src_layer or (dst_layer == src_layer and dst_top != src_top):
                problems.append(f"{where}: {name} (layer {src_layer}) imports {target} (layer {dst_layer})")
    # circles: depth-first search for a back edge
    state: Dict[str, int] = {}
    stack: List[str] = []

    def visit(m: str) -> None:
        state[m] = 1
        stack.append(m)
        for n in sorted(graph[m]):
            if state.get(n) == 1:
                problems.append("import circle: " + " -> ".join(stack[stack.index(n) :] + [n]))
            elif n not in state:
                visit(n)
        stack.pop()
        state[m] = 2

    for m in sorted(graph):
        if m not in state:
            visit(m)
    return problems


def test_the_package_imports_run_one_way():
    root = Path(posemotion.__file__).parent
    assert check_package(root, "posemotion") == []


def test_every_sub_package_has_a_layer():
    root = Path(posemotion.__file__).parent
    tops = {
        p.stem if p.is_file() else p.name
        for p in root.iterdir()
        if (p.suffix == ".py" or (p.is_dir() and (p / "__init__.py").exists()))
    }
    assert tops - {"__init__"} <= set(LAYERS), sorted(tops - set(LAYERS))


def _write(root: Path, files: Dict[str, str]) -> None:
    for rel, text in files.items():
        f = root / rel
        f.parent.mkdir(parents=True, exist_ok=True)
        f.write_text(text)


def test_the_checker_finds_upward_imports_circles_and_the_facade(tmp_path):
    _write(
        tmp_path / "pkg",
        {
            "__init__.py": "from . import geometry, pose\n",
            "_util.py": "",
            "geometry.py": "from .pose import estimator\n",  # layer 1 -> layer 3
            "io/__init__.py": "def f():\n    from ..render import x\n",  # lazy, upward
            "render/__init__.py": "from ..io import y\n",
            "linemod/__init__.py": "from ..render import z\n",  # same layer, other sub-package
            "pose/__init__.py": "",
            "pose/estimator.py": "import pkg\nfrom .checks import c\n",  # the facade
            "pose/checks.py": "from .estimator import e\n",  # circle within pose
        },
    )
    problems = "\n".join(check_package(tmp_path / "pkg", "pkg"))
    assert "pkg.geometry (layer 1) imports pkg.pose.estimator (layer 3)" in problems
    assert "pkg.io (layer 1) imports pkg.render (layer 2)" in problems
    assert "pkg.linemod (layer 2) imports pkg.render (layer 2)" in problems
    assert "pkg.pose.estimator imports pkg itself" in problems
    assert "import circle: pkg.pose.estimator -> pkg.pose.checks -> pkg.pose.estimator" in problems
    assert "import circle: pkg.io -> pkg.render -> pkg.io" in problems
