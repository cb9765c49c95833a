import numpy as np
import pytest


@pytest.fixture
def rng():
    return np.random.default_rng(20191633750)


@pytest.fixture(params=["cython", "numpy"])
def backend(request):
    return request.param
