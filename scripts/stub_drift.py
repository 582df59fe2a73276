"""Compare the hand-written ``_core.pyi`` with the stub pybind11-stubgen derives from the built
extension, so the hand-written types cannot drift from the bindings.

The hand-written stub keeps its richer types (``npt.ArrayLike`` where the binding takes any
array); what must agree is the structure: every public name of the module, every class
member, and for every function and overload the parameter names, their kinds (positional,
keyword-only, ``*args``) and their defaults (a default written as ``...`` matches any).

    python scripts/stub_drift.py            # exit 1 and a list of differences on drift
"""

from __future__ import annotations

import ast
import math
import subprocess
import sys
import tempfile
from pathlib import Path
from typing import Dict, List, Optional, Set, Tuple

Param = Tuple[str, str, Optional[str]]  # name, kind, default (None: none; "...": any)
Signature = Tuple[Param, ...]

DUNDERS_CHECKED = {"__init__", "__call__", "__len__", "__iter__", "__getitem__"}


def _default_text(node: Optional[ast.expr]) -> Optional[str]:
    if node is None:
        return None
    if isinstance(node, ast.Constant) and node.value is Ellipsis:
        return "..."
    return ast.unparse(node)


def _signature(fn: ast.FunctionDef) -> Signature:
    a = fn.args
    positional = a.posonlyargs + a.args
    defaults: List[Optional[ast.expr]] = [None] * (len(positional) - len(a.defaults)) + list(a.defaults)
    params: List[Param] = [(p.arg, "positional", _default_text(d)) for p, d in zip(positional, defaults)]
    if a.vararg is not None:
        params.append((a.vararg.arg, "*args", None))
    params += [(p.arg, "keyword", _default_text(d)) for p, d in zip(a.kwonlyargs, a.kw_defaults)]
    if a.kwarg is not None:
        params.append((a.kwarg.arg, "**kwargs", None))
    return tuple(params)


def _is_property(fn: ast.FunctionDef) -> bool:
    return any(
        (isinstance(d, ast.Name) and d.id == "property") or (isinstance(d, ast.Attribute) and d.attr == "setter")
        for d in fn.decorator_list
    )


class Members:
    """The names a stub declares in one scope: functions (with their signatures), classes,
    properties and attributes."""

    def __init__(self) -> None:
        self.functions: Dict[str, Set[Signature]] = {}
        self.classes: Dict[str, "Members"] = {}
        self.attributes: Set[str] = set()


def _scope(body: List[ast.stmt]) -> Members:
    m = Members()
    for node in body:
        if isinstance(node, ast.FunctionDef):
            if _is_property(node):
                m.attributes.add(node.name)
            else:
                m.functions.setdefault(node.name, set()).add(_signature(node))
        elif isinstance(node, ast.ClassDef):
            m.classes[node.name] = _scope(node.body)
        elif isinstance(node, ast.AnnAssign) and isinstance(node.target, ast.Name):
            m.attributes.add(node.target.id)
        elif isinstance(node, ast.Assign):
            m.attributes.update(t.id for t in node.targets if isinstance(t, ast.Name))
    m.attributes.discard("__all__")
    return m


def _same_default(hand: Optional[str], real: Optional[str]) -> bool:
    if hand == "..." and real is not None:
        return True
    if hand == real:
        return True
    try:
        h, r = ast.literal_eval(hand), ast.literal_eval(real)  # type: ignore[arg-type]
    except (ValueError, SyntaxError, TypeError):
        return False
    if isinstance(h, (int, float)) and isinstance(r, (int, float)) and not isinstance(h, bool):
        return math.isclose(h, r, rel_tol=1e-12, abs_tol=0.0)
    if isinstance(h, (tuple, list)) and isinstance(r, (tuple, list)):
        return list(h) == list(r)
    return h == r


def _same_signature(hand: Signature, real: Signature) -> bool:
    return len(hand) == len(real) and all(
        h[0] == r[0] and h[1] == r[1] and _same_default(h[2], r[2]) for h, r in zip(hand, real)
    )


def _show(sig: Signature) -> str:
    parts = []
    for name, kind, default in sig:
        text = {"*args": "*" + name, "**kwargs": "**" + name}.get(kind, name)
        if kind == "keyword" and not any(p.startswith("*") for p in parts):
            parts.append("*")
        parts.append(text if default is None else f"{text}={default}")
    return "(" + ", ".join(parts) + ")"


def _checked(name: str) -> bool:
    return not name.startswith("_") or name in DUNDERS_CHECKED


def compare(hand: Members, real: Members, where: str = "") -> List[str]:
    """The differences between the hand-written and the generated stub, one line each."""
    out: List[str] = []
    hand_names = set(hand.functions) | set(hand.classes) | hand.attributes
    real_names = set(real.functions) | set(real.classes) | real.attributes
    for name in sorted(n for n in real_names - hand_names if _checked(n)):
        out.append(f"{where}{name}: in the module, missing from the stub")
    for name in sorted(hand_names - real_names):
        if name.startswith("_") and name in hand.attributes and not where:
            continue  # a type alias of the stub itself (``_Limit = ...``)
        out.append(f"{where}{name}: in the stub, not in the module")
    for name in sorted(set(hand.functions) & set(real.functions)):
        for sig in sorted(hand.functions[name]):
            if not any(_same_signature(sig, r) for r in real.functions[name]):
                shown = " | ".join(_show(r) for r in sorted(real.functions[name]))
                out.append(f"{where}{name}{_show(sig)}: the module has {shown}")
    for name in sorted(set(hand.classes) & set(real.classes)):
        out += compare(hand.classes[name], real.classes[name], f"{where}{name}.")
    for name in sorted((set(hand.functions) & real.attributes) | (hand.attributes & set(real.functions))):
        out.append(f"{where}{name}: a method on one side, an attribute on the other")
    return out


def parse(source: str) -> Members:
    return _scope(ast.parse(source).body)


def generated_stub(module: str = "posemotion._core") -> str:
    """The stub pybind11-stubgen writes for the importable ``module``."""
    with tempfile.TemporaryDirectory() as tmp:
        subprocess.run(
            [sys.executable, "-m", "pybind11_stubgen", module, "-o", tmp],
            check=True,
            capture_output=True,
            text=True,
        )
        return (Path(tmp) / (module.replace(".", "/") + ".pyi")).read_text()


def main() -> int:
    import posemotion

    stub = Path(posemotion.__file__).with_name("_core.pyi")
    problems = compare(parse(stub.read_text()), parse(generated_stub()))
    for p in problems:
        print(f"_core.pyi: {p}")
    print(f"stub drift: {len(problems)} difference(s)")
    return 1 if problems else 0


if __name__ == "__main__":
    raise SystemExit(main())
