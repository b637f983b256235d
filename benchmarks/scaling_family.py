"""The robot family of issue 10: a 500 kg spacecraft with A arms of L revolute links.

Links 5-20 kg, 0.3-1 m, joint axes alternating z, y, x; arms mounted around the
spacecraft.  Drawn from a seeded generator, so one (A, L) is always the same robot.
"""
from __future__ import annotations

import math

import numpy as np

__all__ = ["family_robot"]


def family_robot(n_arms: int, n_links: int, seed: int = 0) -> dict:
    """Robot mapping (as a robot YAML would parse) of the A x L family member."""
    rng = np.random.default_rng(seed + 1000 * n_arms + n_links)
    axes = ([0.0, 0.0, 1.0], [0.0, 1.0, 0.0], [1.0, 0.0, 0.0])
    appendages = []
    for a in range(n_arms):
        yaw = 360.0 * a / n_arms
        links = []
        for i in range(n_links):
            mass = float(rng.uniform(5.0, 20.0))
            length = float(rng.uniform(0.3, 1.0))
            radius = 0.05
            # a slender rod along x: I_xx = m r^2 / 2, I_yy = I_zz = m (3 r^2 + L^2) / 12
            ixx = mass * radius ** 2 / 2
            iyy = mass * (3 * radius ** 2 + length ** 2) / 12
            links.append({"name": f"arm{a + 1}_link{i + 1}", "joint": f"arm{a + 1}_joint{i + 1}", "mass": mass,
                          "inertia": [ixx, iyy, iyy], "l": [-length / 2, 0.0, 0.0], "r": [length / 2, 0.0, 0.0],
                          "axis": axes[i % 3], "max_torque": 50.0, "home_deg": float(rng.uniform(-60.0, 60.0))})
        c, s = math.cos(math.radians(yaw)), math.sin(math.radians(yaw))
        appendages.append({"name": f"arm{a + 1}", "r0": [1.0 * c, 1.0 * s, 0.3 * (-1) ** a],
                           "mount_rpy_deg": [0.0, 0.0, yaw], "end_effector": f"ee{a + 1}", "links": links})
    return {"name": f"servicer_{n_arms}x{n_links}", "planar": False,
            "spacecraft": {"name": "bus", "mass": 500.0, "inertia": [400.0, 450.0, 350.0],
                           "max_force": [50.0, 50.0, 50.0], "max_torque": [20.0, 20.0, 20.0]},
            "appendages": appendages,
            "home": {"cm_position": [0.0, 0.0, 0.0], "attitude_rpy_deg": [0.0, 0.0, 0.0]}}
