"""Model uncertainty (P&M §IV.2): the controller's copy of the robot with perturbed mass properties."""
from __future__ import annotations

import numpy as np

from freeflyer.model.description import RobotDescription

__all__ = ["perturbed_description"]


def perturbed_description(desc: RobotDescription, level: float, seed: int) -> RobotDescription:
    """Every body's mass and inertia tensor scaled by its own factor drawn uniformly in
    [1 - level, 1 + level] (level 0.1 = +-10 %); the plant keeps the true values.

    Parameters
    ----------
    level : float in [0, 1)
    seed : int -- the same seed gives the same perturbed model
    """
    if not 0.0 <= level < 1.0:
        raise ValueError(f"uncertainty.level: must be in [0, 1) (got {level})")
    if level == 0.0:
        return desc
    rng = np.random.default_rng(seed)
    n = 1 + desc.n_joints
    mass_factors = rng.uniform(1 - level, 1 + level, n)
    inertia_factors = rng.uniform(1 - level, 1 + level, n)
    return desc.scaled(mass_factors, inertia_factors)
