"""Fixtures of the baselines' tests."""

import pytest
import torch


@pytest.fixture
def one_thread():
    """One intra-op thread: the tests' tensors are tiny, and on a shared 2-core machine a second
    OpenMP thread made the GAML tests 10x slower (110 s against 9 s), not faster."""
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
