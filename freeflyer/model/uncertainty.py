"""Model uncertainty (P&M §IV.2): the controller's copy of the robot with perturbed mass properties."""
from __future__ import annotations

import numpy as np

from freeflyer.model.description import RobotDescription

__all__ = ["perturbed_description", "PERTURBED_BODIES"]


PERTURBED_BODIES = ("all", "spacecraft", "links")


def perturbed_description(desc: RobotDescription, level: float, seed: int, bodies: str = "all") -> RobotDescription:
    """Every body's mass and inertia tensor scaled by its own factor drawn uniformly in
    [1 - level, 1 + level] (level 0.1 = +-10 %); the plant keeps the true values.

    P&M §IV.2 perturbs "the mass properties of the model ... by up to 10%" without saying which
    bodies; ``bodies`` selects them: ``all`` (default: every body, the plain reading), ``spacecraft``
    (body 0 only) or ``links`` (every appendage link only). The factors are drawn for every body in
    all three cases and then kept only for the selected ones, so a seed gives the same factor to a
    body whichever selection it is in.

    Parameters
    ----------
    level : float in [0, 1)
    seed : int -- the same seed gives the same perturbed model
    bodies : one of PERTURBED_BODIES
    """
    if not 0.0 <= level < 1.0:
        raise ValueError(f"uncertainty.level: must be in [0, 1) (got {level})")
    if bodies not in PERTURBED_BODIES:
        raise ValueError(f"uncertainty.bodies: must be one of {', '.join(PERTURBED_BODIES)} (got {bodies!r})")
    if level == 0.0:
        return desc
    rng = np.random.default_rng(seed)
    n = 1 + desc.n_joints
    mass_factors = rng.uniform(1 - level, 1 + level, n)
    inertia_factors = rng.uniform(1 - level, 1 + level, n)
    keep = np.ones(n, bool) if bodies == "all" else (np.arange(n) == 0) == (bodies == "spacecraft")
    mass_factors[~keep] = 1.0
    inertia_factors[~keep] = 1.0
    return desc.scaled(mass_factors, inertia_factors)
