"""The recursive fast path (:mod:`freeflyer.model.recursive`) against the papers' formulation
and against Pinocchio, and the compiled-model cache (warm load, integrity, compiler rule).

* Every entry point of the fast path equals the papers' formulation (``method="lagrangian"``:
  H as the Hessian of T1, C quasi-Lagrangian, Cholesky solve) to 1e-10 relative, on the
  built-ins and random planar and spatial robots, at random inputs.
* Robots too large for the Lagrangian derivation (4 arms x 7 links, planar and spatial) are
  checked against Pinocchio: accelerations, mass matrix, momentum, J* (zero-momentum motion),
  through the CasADi interpreter so the suite compiles nothing large.
* A cache hit loads without any symbolic derivation; a truncated, empty or garbage library,
  and a corrupt cached FMU, are rebuilt with a warning and the run succeeds; no build folder
  is left behind; ``CC`` naming a missing or broken compiler falls back (auto) or fails
  (compiled) with one line.
"""
from __future__ import annotations

import logging
import os
import shutil
import sys
import zipfile
from pathlib import Path

import casadi as ca
import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))

import freeflyer  # noqa: E402
from freeflyer.model import codegen, dynamics  # noqa: E402
from freeflyer.model import robot as robot_module  # noqa: E402
from freeflyer.model.description import parse_robot  # noqa: E402
from freeflyer.model.dynamics import derive_functions, mass_parameters  # noqa: E402
from freeflyer.model.kinematics import body_kinematics  # noqa: E402
from freeflyer.model.recursive import tree_kinematics  # noqa: E402
from random_robots import random_robot_dict  # noqa: E402

REL = 1e-10


def _close(a, b, rel=REL) -> bool:
    a, b = np.asarray(a, dtype=float), np.asarray(b, dtype=float)
    return a.shape == b.shape and np.max(np.abs(a - b)) <= rel * max(np.max(np.abs(b)), 1e-300) + 1e-15


def _random_inputs(fn, rng):
    """Inputs for every argument but the mass properties: valid-looking random vectors."""
    return [rng.normal(size=(fn.size1_in(i), fn.size2_in(i))) for i in range(fn.n_in() - 1)]


REFERENCE_CASES = {
    "pm_planar_3arm": lambda: freeflyer.load_robot("pm_planar_3arm", backend="casadi").description,
    "uy_3dof": lambda: freeflyer.load_robot("uy_3dof", backend="casadi").description,
    "random_planar_2x3": lambda: parse_robot(random_robot_dict(np.random.default_rng(11), 2, 3, planar=True)),
    "random_spatial_2x3": lambda: parse_robot(random_robot_dict(np.random.default_rng(12), 2, 3)),
    "random_spatial_3x123": lambda: parse_robot(random_robot_dict(np.random.default_rng(13), 3, (1, 2, 3))),
}


@pytest.mark.parametrize("name", list(REFERENCE_CASES))
def test_fast_path_equals_papers_formulation(name):
    desc = REFERENCE_CASES[name]()
    fast = derive_functions(desc)
    ref = derive_functions(desc, method="lagrangian")
    assert fast.keys() == ref.keys()
    rng = np.random.default_rng(7)
    params = [mass_parameters(desc), mass_parameters(desc.scaled(rng.uniform(0.5, 2.0, desc.n_joints + 1),
                                                                 rng.uniform(0.5, 2.0, desc.n_joints + 1)))]
    for p in params:
        for _ in range(3):
            for key, fn in fast.items():
                args = _random_inputs(fn, rng)
                got, want = fn.call([*args, p]), ref[key].call([*args, p])
                for k, (g, w) in enumerate(zip(got, want)):
                    assert _close(g.full(), w.full()), f"{name}: {key} output {k}"


def test_tree_kinematics_equals_barycentric_sums():
    """O(n) forward kinematics = P&M Eq. (3)-(4) barycentric sums, 4 arms x 7 links."""
    desc = parse_robot(random_robot_dict(np.random.default_rng(21), 4, 7))
    theta = ca.SX.sym("theta", desc.n_joints)
    masses = [desc.spacecraft.mass] + [link.mass for link in desc.links]
    a = tree_kinematics(desc, theta, masses)[0]
    b = body_kinematics(desc, theta, masses)
    assert a.chain == b.chain and a.ee_body == b.ee_body
    th = np.random.default_rng(3).uniform(-np.pi, np.pi, desc.n_joints)
    for field in ("R_0b", "r_C", "r_frame", "z_axes", "r_ee"):
        fa = ca.Function("a", [theta], getattr(a, field))(th)
        fb = ca.Function("b", [theta], getattr(b, field))(th)
        for x, y in zip(fa, fb):
            assert _close(x.full(), y.full(), 1e-12), field


# ------------------------------------------------------------------ large robots vs Pinocchio

def _zero_momentum_ee_velocity(ref, q, theta_dot, ee):
    """Pinocchio: the inertial (linear, angular) velocity of end effector ``ee`` when the joints
    move at theta_dot and the base moves so that the total momentum stays zero (U&Y Eq. 19-20)."""
    import pinocchio as pin

    q_pin, _ = ref.to_pinocchio(q, np.zeros(ref.robot.nv))
    Ag = pin.ccrba(ref.model, ref.data, q_pin, np.zeros(ref.nv)).copy()
    v_pin = np.zeros(ref.nv)
    v_pin[ref.idx_v] = theta_dot
    v_pin[:6] = np.linalg.solve(Ag[:, :6], -Ag[:, 6:] @ v_pin[6:])
    pin.forwardKinematics(ref.model, ref.data, q_pin, v_pin)
    pin.updateFramePlacements(ref.model, ref.data)
    vel = pin.getFrameVelocity(ref.model, ref.data, ref.frame_ids[ee], pin.LOCAL_WORLD_ALIGNED)
    return np.concatenate([vel.linear, vel.angular])


@pytest.mark.parametrize("planar", [False, True], ids=["spatial_4x7", "planar_4x7"])
def test_large_random_robot_matches_pinocchio(planar):
    pytest.importorskip("pinocchio")
    from pinocchio_reference import PinocchioReference

    robot = freeflyer.load_robot(random_robot_dict(np.random.default_rng(31 + planar), 4, 7, planar=planar),
                                 backend="casadi")
    ref = PinocchioReference(robot)
    rng = np.random.default_rng(5)
    for _ in range(1):  # one random state: the derivation, not the evaluation, is the cost here
        q, v = robot.random_state(rng)
        u = rng.uniform(-1, 1, robot.nu) * robot.actuator_limits
        assert _close(robot.forward_dynamics(q, v, u), ref.forward_dynamics(q, v, u), 1e-9)
        A = ref.velocity_map(q)
        import pinocchio as pin

        q_pin, _ = ref.to_pinocchio(q, v)
        M_pin = pin.crba(ref.model, ref.data, q_pin)
        M_pin = np.triu(M_pin) + np.triu(M_pin, 1).T
        assert _close(robot.mass_matrix(q), A.T @ M_pin @ A, 1e-9)
        p, L = robot.momentum(q, v)
        q_pin, v_pin = ref.to_pinocchio(q, v)
        pin.computeCentroidalMomentum(ref.model, ref.data, q_pin, v_pin)
        hg = ref.data.hg
        assert _close(p, hg.linear, 1e-9) and _close(L, hg.angular, 1e-9)
        theta_dot = rng.normal(size=robot.layout.n_joints)
        rows = [0, 1, 5] if robot.planar else list(range(6))
        for ee in robot.end_effector_names:
            want = _zero_momentum_ee_velocity(ref, q, theta_dot, ee)[rows]
            assert _close(robot.generalized_jacobian(q, ee) @ theta_dot, want, 1e-9), ee


# ------------------------------------------------------------------ batch entry point

@pytest.mark.parametrize("backend", ["auto", "casadi"])
def test_forward_dynamics_batch_equals_single_calls(backend):
    robot = freeflyer.load_robot("uy_3dof", backend=backend)
    rng = np.random.default_rng(2)
    n = 7
    Q = np.array([robot.random_state(rng)[0] for _ in range(n)])
    V, U = rng.normal(size=(n, robot.nv)), rng.normal(size=(n, robot.nu))
    want = np.array([robot.forward_dynamics(Q[k], V[k], U[k]) for k in range(n)])
    assert np.allclose(robot.forward_dynamics_batch(Q, V, U), want, rtol=1e-13, atol=1e-13)
    shared = robot.forward_dynamics_batch(Q, V, U[0])  # one input vector for every state
    assert np.allclose(shared[3], robot.forward_dynamics(Q[3], V[3], U[0]), rtol=1e-13, atol=1e-13)
    with pytest.raises(ValueError, match="forward_dynamics_batch: V"):
        robot.forward_dynamics_batch(Q, V[:, :3], U)
    with pytest.raises(ValueError, match="different numbers of rows"):
        robot.forward_dynamics_batch(Q, V[:3], U)


# ------------------------------------------------------------------ cache

TINY = random_robot_dict(np.random.default_rng(41), 1, 2, name="tiny_cache_robot")


@pytest.fixture
def fresh_cache(tmp_path, monkeypatch):
    """An empty code cache and no in-process model cache (the call extension stays loaded)."""
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(tmp_path))
    monkeypatch.setattr(robot_module, "_CODE_CACHE", {})
    return tmp_path


def _model_libraries(cache: Path) -> list[Path]:
    return sorted(cache.glob("ff_tiny_cache_robot_*.so"))


def _state(robot):
    rng = np.random.default_rng(1)
    q, v = robot.random_state(rng)
    return q, v, rng.normal(size=robot.nu)


def test_warm_load_derives_nothing(fresh_cache, monkeypatch):
    robot = freeflyer.load_robot(TINY)
    assert robot.backend == "compiled"
    q, v, u = _state(robot)
    expected = robot.forward_dynamics(q, v, u)
    monkeypatch.setattr(robot_module, "_CODE_CACHE", {})

    def no_derivation(*_a, **_k):
        raise AssertionError("a cache hit must not derive the model")

    monkeypatch.setattr(robot_module, "derive_functions", no_derivation)
    monkeypatch.setattr(dynamics, "derive_functions", no_derivation)
    warm = freeflyer.load_robot(TINY)
    assert warm.backend == "compiled"
    assert np.array_equal(warm.forward_dynamics(q, v, u), expected)


@pytest.mark.parametrize("damage", ["truncated", "empty", "garbage"])
def test_damaged_library_is_rebuilt(fresh_cache, monkeypatch, caplog, damage):
    robot = freeflyer.load_robot(TINY)
    q, v, u = _state(robot)
    expected = robot.forward_dynamics(q, v, u)
    (lib,) = _model_libraries(fresh_cache)
    size = lib.stat().st_size
    # The damage arrives as a new file, as from another process: this process has the library
    # mapped, and damaging that very file in place would crash the test run itself.
    damaged = lib.with_name("damaged.tmp")
    shutil.copyfile(lib, damaged)
    if damage == "truncated":
        os.truncate(damaged, 1000)
    elif damage == "empty":
        damaged.write_bytes(b"")
    else:
        damaged.write_bytes(np.random.default_rng(0).bytes(size))
    os.replace(damaged, lib)
    monkeypatch.setattr(robot_module, "_CODE_CACHE", {})
    with caplog.at_level(logging.WARNING, logger="freeflyer.cache"):
        again = freeflyer.load_robot(TINY)
    warnings = [r.getMessage() for r in caplog.records if r.name == "freeflyer.cache"]
    assert len(warnings) == 1 and "rebuilding" in warnings[0] and "\n" not in warnings[0]
    assert again.backend == "compiled"
    assert np.array_equal(again.forward_dynamics(q, v, u), expected)
    assert codegen.verified(lib, "model library") is not None
    assert not list(fresh_cache.glob("tmp-build-*"))


def test_damaged_call_extension_is_rebuilt(fresh_cache, monkeypatch, caplog):
    loaded = codegen._fast_call()
    assert loaded is not None
    # A copy of this process's extension in another cache (a new file: truncating a library the
    # process has mapped would be the very Bus error the check prevents, raised by the test).
    other = fresh_cache / "other"
    other.mkdir()
    monkeypatch.setenv("FREEFLYER_CACHE_DIR", str(other))
    ext = other / Path(loaded.__file__).name
    shutil.copyfile(loaded.__file__, ext)
    shutil.copyfile(loaded.__file__ + ".json", str(ext) + ".json")
    os.truncate(ext, 100)
    with caplog.at_level(logging.WARNING, logger="freeflyer.cache"):
        mod = codegen._load_fast_call()
    assert mod is not None and hasattr(mod, "Bound")
    assert any("call extension" in r.getMessage() for r in caplog.records)
    assert codegen.verified(ext, "call extension") is not None


def test_interrupted_and_stale_builds_leave_no_folders(fresh_cache, monkeypatch):
    stale = fresh_cache / "tmp-build-999999999-dead"  # a pid that cannot exist
    stale.mkdir()
    (stale / "part.c").write_text("/* left by a killed build */")

    def interrupted(*_a, **_k):
        raise KeyboardInterrupt

    monkeypatch.setattr(codegen, "_run_parallel", interrupted)
    with pytest.raises(KeyboardInterrupt):
        freeflyer.load_robot(TINY)
    assert not list(fresh_cache.glob("tmp-build-*"))
    assert not _model_libraries(fresh_cache)


def test_corrupt_cached_fmu_is_rebuilt(fresh_cache, caplog):
    from freeflyer.fmu.builder import cached_fmu
    from freeflyer.scenarios.fmu_plant import FMUPlant

    robot = freeflyer.load_robot(TINY)
    path = cached_fmu(robot)
    path.write_bytes(b"PK\x03\x04 not really a zip archive")
    with caplog.at_level(logging.WARNING, logger="freeflyer.cache"):
        again = cached_fmu(robot)
    assert again == path and zipfile.is_zipfile(path)
    assert any("plant FMU" in r.getMessage() for r in caplog.records)
    x0 = np.concatenate([robot.home_configuration(), np.zeros(robot.nv)])
    with FMUPlant(path) as plant:
        x1 = plant.step(x0, np.zeros(robot.nu), 0.01)
    assert np.all(np.isfinite(x1))
    assert not list((fresh_cache / "fmu").glob("tmp-build-*"))


@pytest.mark.parametrize("cc", ["/nonexistent/cc", "false"])
def test_unusable_compiler_falls_back_or_fails_in_one_line(fresh_cache, monkeypatch, caplog, cc):
    monkeypatch.setenv("CC", cc)
    with pytest.raises(codegen.CompilerError) as err:
        freeflyer.load_robot(TINY, backend="compiled")
    assert "\n" not in str(err.value) and "install gcc" in str(err.value)
    monkeypatch.setattr(robot_module, "_CODE_CACHE", {})
    with caplog.at_level(logging.WARNING, logger="freeflyer.model"):
        robot = freeflyer.load_robot(TINY)
    assert robot.backend == "casadi"
    (msg,) = [r.getMessage() for r in caplog.records if r.name == "freeflyer.model"]
    assert "install gcc" in msg and "CasADi interpreter" in msg and "\n" not in msg
    q, v, u = _state(robot)
    assert np.all(np.isfinite(robot.forward_dynamics(q, v, u)))


def test_one_compiler_rule_for_model_and_fmu(monkeypatch):
    from freeflyer.fmu.builder import FMUBuildError, find_compiler

    monkeypatch.setenv("CC", "/nonexistent/cc")
    with pytest.raises(codegen.CompilerError) as model_err:
        codegen.find_compiler()
    with pytest.raises(FMUBuildError) as fmu_err:
        find_compiler()
    assert str(model_err.value) == str(fmu_err.value)


def test_cache_hit_needs_no_compiler(fresh_cache, monkeypatch):
    freeflyer.load_robot(TINY)
    monkeypatch.setattr(robot_module, "_CODE_CACHE", {})
    monkeypatch.setenv("CC", "/nonexistent/cc")
    assert freeflyer.load_robot(TINY, backend="compiled").backend == "compiled"
