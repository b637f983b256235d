"""Random, valid robot mappings for ``freeflyer.parse_robot`` / ``freeflyer.load_robot``.

The generated robots are deliberately irregular (skewed inertia tensors, link
CMs off the joint line, oblique joint axes, twists and mount rotations) so that
a comparison against an independent engine exercises every term of the model.
Everything is drawn from the generator passed in, so a seeded generator always
gives the same robot (and therefore hits the compiled-model cache).
"""
from __future__ import annotations

from typing import Any, Sequence

import numpy as np

__all__ = ["random_robot_dict", "random_inertia", "random_rotation"]


def random_rotation(rng: np.random.Generator) -> np.ndarray:
    """A uniformly distributed rotation matrix (from a uniform unit quaternion)."""
    x, y, z, w = rng.normal(size=4)
    n = np.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])


def random_inertia(rng: np.random.Generator, mass: float, size: float) -> np.ndarray:
    """A random SPD inertia tensor (3, 3) that satisfies the triangle inequality.

    The principal moments come from the second moments ``s_k = mass * (a_k size)^2``
    of a mass distribution along the principal axes: ``I_1 = s_2 + s_3`` etc., which
    gives strictly ``I_i + I_j > I_k`` for every permutation.  They are then rotated
    by a random rotation.  The result is symmetrised exactly.
    """
    s = mass * (rng.uniform(0.05, 0.6, size=3) * size) ** 2
    moments = np.array([s[1] + s[2], s[0] + s[2], s[0] + s[1]])
    R = random_rotation(rng)
    I = R @ np.diag(moments) @ R.T
    return 0.5 * (I + I.T)


def _random_vector(rng: np.random.Generator, lo: float, hi: float, planar: bool) -> np.ndarray:
    d = rng.normal(size=3)
    if planar:
        d[2] = 0.0
    d /= np.linalg.norm(d)
    return d * rng.uniform(lo, hi)


def _unit(rng: np.random.Generator) -> np.ndarray:
    d = rng.normal(size=3)
    return d / np.linalg.norm(d)


def _floats(a) -> list:
    return [float(x) for x in np.ravel(a)]


def random_robot_dict(rng: np.random.Generator, n_arms: int, links_per_arm: int | Sequence[int],
                      planar: bool = False, name: str | None = None) -> dict[str, Any]:
    """A random robot mapping with ``n_arms`` appendages.

    Parameters
    ----------
    rng : numpy Generator (seed it for reproducibility)
    n_arms : number of appendages (>= 1)
    links_per_arm : an int (every arm) or a sequence of ``n_arms`` ints
    planar : all joint axes +z, zero twist, vectors in the x-y plane, yaw-only
        mounts and scalar (I_zz) inertias
    name : robot name (default: derived from the shape, e.g. ``random_s_3x234``)

    Spacecraft mass 100-500 kg, link masses 1-50 kg; inertias are random SPD tensors
    satisfying the triangle inequality (spatial; planar gets a random scalar I_zz).
    """
    if isinstance(links_per_arm, (int, np.integer)):
        links = [int(links_per_arm)] * n_arms
    else:
        links = [int(n) for n in links_per_arm]
        if len(links) != n_arms:
            raise ValueError(f"links_per_arm has {len(links)} entries for {n_arms} arms")
    if n_arms < 1 or min(links) < 1:
        raise ValueError("need at least one arm and one link per arm")
    if name is None:
        name = f"random_{'p' if planar else 's'}_{n_arms}x{''.join(str(n) for n in links)}"

    sc_mass = float(rng.uniform(100.0, 500.0))
    if planar:
        sc_inertia: Any = float(sc_mass * rng.uniform(0.1, 0.5))
        max_force: Any = _floats(rng.uniform(10.0, 50.0, 2))
        max_torque: Any = float(rng.uniform(5.0, 20.0))
    else:
        sc_inertia = random_inertia(rng, sc_mass, 1.5).tolist()
        max_force = _floats(rng.uniform(10.0, 50.0, 3))
        max_torque = _floats(rng.uniform(5.0, 20.0, 3))

    appendages = []
    for a, n_links in enumerate(links):
        app_name = f"arm{a + 1}"
        if planar:
            mount = [0.0, 0.0, float(rng.uniform(-180.0, 180.0))]
        else:
            mount = [float(rng.uniform(-180.0, 180.0)), float(rng.uniform(-80.0, 80.0)),
                     float(rng.uniform(-180.0, 180.0))]
        link_list = []
        for i in range(n_links):
            mass = float(rng.uniform(1.0, 50.0))
            length = float(rng.uniform(0.3, 1.5))
            if planar:
                inertia: Any = float(mass * length ** 2 * rng.uniform(0.02, 0.15))
                axis = [0.0, 0.0, 1.0]
                twist = 0.0
            else:
                inertia = random_inertia(rng, mass, length).tolist()
                axis = _floats(_unit(rng))
                twist = float(rng.uniform(-180.0, 180.0))
            # CM somewhere near the middle of the link, off the joint line.
            direction = _random_vector(rng, 1.0, 1.0, planar)
            off = _random_vector(rng, 0.0, 0.2 * length, planar)
            frac = rng.uniform(0.3, 0.7)
            l_vec = -frac * length * direction + off
            r_vec = (1.0 - frac) * length * direction + off
            link_list.append({
                "name": f"{app_name}_link{i + 1}",
                "joint": f"{app_name}_joint{i + 1}",
                "mass": mass,
                "inertia": inertia,
                "l": _floats(l_vec),
                "r": _floats(r_vec),
                "axis": axis,
                "twist_deg": twist,
                "max_torque": float(rng.uniform(5.0, 50.0)),
                "home_deg": float(rng.uniform(-180.0, 180.0)),
            })
        appendages.append({
            "name": app_name,
            "r0": _floats(_random_vector(rng, 0.5, 1.5, planar)),
            "mount_rpy_deg": mount,
            "end_effector": f"{app_name}_ee",
            "links": link_list,
        })

    if planar:
        home = {"cm_position": _floats(rng.normal(size=2)), "attitude_deg": float(rng.uniform(-180.0, 180.0))}
    else:
        home = {"cm_position": _floats(rng.normal(size=3)),
                "attitude_rpy_deg": _floats(rng.uniform(-60.0, 60.0, 3))}
    return {
        "name": name,
        "planar": planar,
        "spacecraft": {
            "name": "spacecraft",
            "mass": sc_mass,
            "inertia": sc_inertia,
            "max_force": max_force,
            "max_torque": max_torque,
        },
        "appendages": appendages,
        "home": home,
    }
