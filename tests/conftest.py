"""Shared test configuration: headless rendering, and the golden-file switch.

Golden files under ``tests/golden/`` are refreshed with ``pytest --update-golden`` (or
``KT_UPDATE_GOLDEN=1``), never by hand.
"""

from __future__ import annotations

import os

import pytest

from ktdsl.blas_threads import use_one_blas_thread

os.environ.setdefault("MUJOCO_GL", "egl")
# The same BLAS threading as the kt command, so forked bench jobs behave as they do there.
use_one_blas_thread()


def pytest_addoption(parser: pytest.Parser) -> None:
    parser.addoption("--update-golden", action="store_true", help="Rewrite golden files from current output.")


@pytest.fixture
def update_golden(request: pytest.FixtureRequest) -> bool:
    return os.environ.get("KT_UPDATE_GOLDEN") == "1" or bool(request.config.getoption("--update-golden"))
