"""The arm tests need the ``[arm]`` extra (Pinocchio and example-robot-data; the test extra has both)."""

import pytest

pytest.importorskip("pinocchio")

from posemotion import arm as pm_arm


@pytest.fixture(scope="session")
def panda():
    return pm_arm.load("panda")
