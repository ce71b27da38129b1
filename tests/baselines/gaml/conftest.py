"""The GAML tests run on one intra-op thread: their tensors are tiny, and on a shared 2-core machine
a second OpenMP thread made them 10x slower (110 s against 9 s), not faster."""

import pytest
import torch


@pytest.fixture(autouse=True)
def _one_thread():
    threads = torch.get_num_threads()
    torch.set_num_threads(1)
    yield
    torch.set_num_threads(threads)
