"""The hand-written ``_core.pyi`` agrees with the built extension (scripts/stub_drift.py)."""

import importlib.util
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[3]
_spec = importlib.util.spec_from_file_location("stub_drift", ROOT / "scripts" / "stub_drift.py")
stub_drift = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(stub_drift)

STUB = ROOT / "python/posemotion/_core.pyi"


@pytest.fixture(scope="module")
def generated():
    if importlib.util.find_spec("pybind11_stubgen") is None:
        pytest.skip("pybind11-stubgen is not installed (it is in the test extra)")
    return stub_drift.parse(stub_drift.generated_stub())


def test_the_stub_matches_the_extension(generated):
    assert stub_drift.compare(stub_drift.parse(STUB.read_text()), generated) == []


@pytest.mark.parametrize(
    "old, new, needle",
    [
        ("def skew(w: npt.ArrayLike)", "def skew(omega: npt.ArrayLike)", "skew(omega)"),
        (
            'def validate_pose(H: npt.ArrayLike, name: str = "H")',
            "def validate_pose(H: npt.ArrayLike)",
            "validate_pose(H): the module has (H, name='H')",
        ),
        ("def vee(S: npt.ArrayLike) -> np.ndarray: ...\n", "", "vee: in the module, missing from the stub"),
        (
            "def rodrigues(axis: npt.ArrayLike, angle: float)",
            "def rodrigues(axis: npt.ArrayLike, *, angle: float)",
            "rodrigues(axis, *, angle)",
        ),
    ],
)
def test_drift_is_reported(generated, old, new, needle):
    text = STUB.read_text()
    assert old in text
    problems = stub_drift.compare(stub_drift.parse(text.replace(old, new, 1)), generated)
    assert any(needle in p for p in problems), problems


def test_members_and_defaults_are_compared():
    real = stub_drift.parse("class A:\n    def f(self, x: int = 1) -> None: ...\n    @property\n    def p(self): ...\n")
    hand = stub_drift.parse("class A:\n    def f(self, x: int = 2) -> None: ...\n    def p(self): ...\n    q: int\n")
    problems = stub_drift.compare(hand, real)
    assert "A.f(self, x=2): the module has (self, x=1)" in problems
    assert "A.q: in the stub, not in the module" in problems
    assert "A.p: a method on one side, an attribute on the other" in problems
    assert stub_drift.compare(stub_drift.parse("def g(a=...): ..."), stub_drift.parse("def g(a=0.5): ...")) == []
