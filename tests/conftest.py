import numpy as np
import pytest

import freeflyer


@pytest.fixture(scope="session")
def pm_robot():
    return freeflyer.load_robot("pm_planar_3arm")


@pytest.fixture(scope="session")
def uy_robot():
    return freeflyer.load_robot("uy_3dof")


@pytest.fixture(scope="session", params=["pm_planar_3arm", "uy_3dof"])
def builtin_robot(request, pm_robot, uy_robot):
    return pm_robot if request.param == "pm_planar_3arm" else uy_robot


@pytest.fixture
def rng():
    return np.random.default_rng(20261215)
