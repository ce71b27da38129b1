"""The GAML tests run on one intra-op thread (`tests/baselines/conftest.py::one_thread`)."""

import pytest


@pytest.fixture(autouse=True)
def _one_thread(one_thread):
    yield
