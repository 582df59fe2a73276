"""Pinocchio, imported once with a clear message when it is missing."""

from __future__ import annotations

INSTALL_HINT = "pip install 'posemotion[arm]' (the PyPI packages pin and example-robot-data)"

try:
    import pinocchio as pin
except ImportError as exc:  # the optional extra is not installed
    raise ImportError(f"posemotion.arm needs Pinocchio: {INSTALL_HINT}") from exc

__all__ = ["INSTALL_HINT", "pin"]
