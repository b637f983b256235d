"""The FMU's variables and its ``modelDescription.xml`` (FMI 2.0 and 3.0), from one robot.

One table of variables (:func:`model_variables`) serves both FMI versions and the C side
(``ff_model_config.h``, :func:`config_header`): value references are shared, and a variable's
value reference is its position in the table (FMI 2 ``index`` = value reference + 1).

Variables::

    time                                    independent variable, s
    u_<actuator>                            inputs, N or N.m (thrusters in the spacecraft frame, joints)
    q_<coordinate>, v_<velocity>            state outputs, the Parquet column names of the simulator
    r0_x..z, T0_11..33                      spacecraft CM position (inertial) and attitude T0 (spacecraft -> inertial)
    r_<ee>_x..z                             end-effector positions, inertial
    P_x..z, L_x..z                          linear momentum, angular momentum about the system CM, inertial
    q0_*, v0_*                              initial state (fixed parameters; start = home configuration, at rest)
    m_<body>, I<ab>_<body>                  masses and inertias about each body's CM, body frame (fixed parameters);
                                            entries the model does not depend on (e.g. Ixx of a planar robot)
                                            are constants
    rtol, atol, h_max, max_steps            the Dormand-Prince 5(4) integrator inside doStep (tunable)
"""
from __future__ import annotations

import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

from freeflyer.model.dynamics import PARAMS_PER_BODY

__all__ = ["Variable", "ModelLayout", "model_variables", "model_description_xml", "build_description_xml",
           "config_header", "FMU_FUNCTIONS", "LOG_CATEGORIES"]

# The generated model functions the FMU compiles (C symbols ff_<name>).
FMU_FUNCTIONS = ("state_derivative", "body_poses", "end_effector_poses", "momentum")

# SI base-unit exponents of every unit the FMU declares.
_UNITS = {
    "s": {"s": 1}, "m": {"m": 1}, "rad": {"rad": 1}, "kg": {"kg": 1}, "kg.m2": {"kg": 1, "m": 2},
    "m/s": {"m": 1, "s": -1}, "rad/s": {"rad": 1, "s": -1}, "N": {"kg": 1, "m": 1, "s": -2},
    "N.m": {"kg": 1, "m": 2, "s": -2}, "N.s": {"kg": 1, "m": 1, "s": -1}, "N.m.s": {"kg": 1, "m": 2, "s": -1},
    "1": {}, "1/s": {"s": -1}, "m/s2": {"m": 1, "s": -2}, "rad/s2": {"rad": 1, "s": -2},
}

LOG_CATEGORIES = (  # same order as ff_log_category_names in csrc/ff_fmu.c
    ("logStatusError", "errors (always reported)"),
    ("logStatusWarning", "warnings (always reported)"),
    ("logStatusInfo", "information, with debug logging on"),
)

# kind -> (causality, variability, initial, C kind)
_KINDS = {
    "time": ("independent", "continuous", None, "FF_K_TIME"),
    "input": ("input", "continuous", None, "FF_K_INPUT"),
    "state": ("output", "continuous", "calculated", "FF_K_OUT_STATE"),
    "pose": ("output", "continuous", "calculated", "FF_K_OUT_POSE"),
    "ee": ("output", "continuous", "calculated", "FF_K_OUT_EE"),
    "momentum": ("output", "continuous", "calculated", "FF_K_OUT_MOMENTUM"),
    "fixed": ("parameter", "fixed", "exact", "FF_K_FIXED"),
    "tunable": ("parameter", "tunable", "exact", "FF_K_TUNABLE"),
    "constant": ("local", "constant", "exact", "FF_K_CONSTANT"),
    "derivative": ("local", "continuous", "calculated", "FF_K_OUT_DERIV"),
}
_INERTIA_NAMES = ("Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz")


@dataclass(frozen=True)
class Variable:
    name: str
    vr: int
    kind: str
    description: str
    unit: str | None = None
    start: float | int | None = None
    type: str = "Float64"  # Float64 | Int32
    min: float | int | None = None
    max: float | int | None = None
    derivative_of: int | None = None  # vr of the continuous state this is the time derivative of

    @property
    def causality(self) -> str:
        return _KINDS[self.kind][0]

    @property
    def variability(self) -> str:
        return _KINDS[self.kind][1]

    @property
    def initial(self) -> str | None:
        return _KINDS[self.kind][2]

    @property
    def is_output(self) -> bool:
        return self.causality == "output"

    @property
    def is_derivative(self) -> bool:
        return self.derivative_of is not None


@dataclass
class ModelLayout:
    """Variables of one robot's FMU plus where each group starts (value references)."""

    robot_name: str
    model_identifier: str
    nq: int
    nv: int
    nu: int
    n_body: int
    n_ee: int
    quat_index: int  # index of the quaternion in q, -1 for planar robots
    variables: list[Variable]
    offsets: dict[str, int]
    dependencies: dict[int, list[int]] = field(default_factory=dict)  # output vr -> known vrs at init

    @property
    def n_real(self) -> int:
        return sum(v.type == "Float64" for v in self.variables)

    def by_name(self) -> dict[str, Variable]:
        return {v.name: v for v in self.variables}


def _coordinate_info(robot):
    """(unit, description) per q, v and u entry."""
    nt = 2 if robot.planar else 3
    joints = robot.joint_names
    q_info, v_info, u_info = [], [], []
    for i, n in enumerate(robot.coordinate_names):
        if i < nt:
            q_info.append(("m", f"system CM position {n[0]}, inertial (P&M Eq. 1)"))
        elif robot.planar and i == 2:
            q_info.append(("rad", "spacecraft attitude angle about z"))
        elif not robot.planar and i < 7:
            q_info.append(("1", f"spacecraft attitude quaternion, {n[-1]} component (x, y, z, w; spacecraft -> inertial)"))
        else:
            q_info.append(("rad", f"angle of {joints[i - (3 if robot.planar else 7)]}"))
    for i, n in enumerate(robot.velocity_names):
        if i < nt:
            v_info.append(("m/s", f"system CM velocity {n[0]}, inertial"))
        elif robot.planar and i == 2:
            v_info.append(("rad/s", "spacecraft angular rate about z"))
        elif not robot.planar and i < 6:
            v_info.append(("rad/s", f"spacecraft angular velocity {n[-1]}, spacecraft frame"))
        else:
            v_info.append(("rad/s", f"rate of {joints[i - (3 if robot.planar else 6)]}"))
    for i, n in enumerate(robot.actuator_names):
        if i < nt:
            u_info.append(("N", f"thruster force along the spacecraft {n[-1]} axis, spacecraft frame"))
        elif i < (3 if robot.planar else 6):
            u_info.append(("N.m", f"thruster torque about the spacecraft {n[-1]} axis, spacecraft frame"))
        else:
            u_info.append(("N.m", f"torque of {n}"))
    return q_info, v_info, u_info


def _parameter_dependencies(functions) -> np.ndarray:
    """Which mass-property entries any FMU function depends on (structurally)."""
    used = None
    for name in FMU_FUNCTIONS:
        fn = functions[name]
        ip = fn.n_in() - 1
        for o in range(fn.n_out()):
            rows, cols = fn.sparsity_jac(ip, o).get_triplet()
            dep = np.zeros(fn.size1_in(ip), bool)
            dep[np.asarray(cols, dtype=int)] = True
            used = dep if used is None else used | dep
    return used


def _jac_deps(fn, i_in: int, i_out: int) -> dict[int, set[int]]:
    """Output element (column-major) -> input entries it depends on."""
    rows, cols = fn.sparsity_jac(i_in, i_out).get_triplet()
    out: dict[int, set[int]] = {}
    for r, c in zip(rows, cols):
        out.setdefault(int(r), set()).add(int(c))
    return out


def model_variables(robot, model_identifier: str, rtol: float = 1e-10, atol: float = 1e-12) -> ModelLayout:
    """The FMU's variable table for ``robot`` (a :class:`freeflyer.Robot`)."""
    fns = robot.symbolic
    nq, nv, nu = robot.nq, robot.nv, robot.nu
    bodies, ees = robot.body_names, robot.end_effector_names
    nb, ne = len(bodies), len(ees)
    _check_shapes(fns, nq, nv, nu, nb, ne)
    q_info, v_info, u_info = _coordinate_info(robot)
    home = robot.home_configuration()
    params = robot.parameters
    used = _parameter_dependencies(fns)
    variables: list[Variable] = []
    offsets: dict[str, int] = {}

    def add(kind, name, description, unit=None, start=None, type_="Float64", minimum=None, maximum=None):
        variables.append(Variable(name, len(variables), kind, description, unit, start, type_, minimum, maximum))

    add("time", "time", "simulation time", "s")
    offsets["u"] = len(variables)
    # The actuator limits (Table II for pm_planar_3arm) are the inputs' declared min/max; with
    # saturate_inputs = 1 (default) doStep clips each input to them, as the closed loop does.
    for n, (unit, desc), limit in zip(robot.actuator_names, u_info, robot.actuator_limits):
        add("input", f"u_{n}", f"{desc}; |u| <= {float(limit):g}", unit, 0.0, minimum=-float(limit),
            maximum=float(limit))
    offsets["q"] = len(variables)
    for n, (unit, desc) in zip(robot.coordinate_names, q_info):
        add("state", f"q_{n}", desc, unit)
    offsets["v"] = len(variables)
    for n, (unit, desc) in zip(robot.velocity_names, v_info):
        add("state", f"v_{n}", desc, unit)
    offsets["r0"] = len(variables)
    for a in "xyz":
        add("pose", f"r0_{a}", f"spacecraft ({bodies[0]}) CM position {a}, inertial", "m")
    offsets["T0"] = len(variables)
    for i in range(3):
        for j in range(3):
            add("pose", f"T0_{i + 1}{j + 1}", f"spacecraft attitude T0 (spacecraft -> inertial), row {i + 1} column {j + 1}", "1")
    offsets["ee"] = len(variables)
    for e in ees:
        for a in "xyz":
            add("ee", f"r_{e}_{a}", f"end-effector {e} position {a}, inertial", "m")
    offsets["P"] = len(variables)
    for a in "xyz":
        add("momentum", f"P_{a}", f"linear momentum {a}, inertial (U&Y Eq. 2)", "N.s")
    offsets["L"] = len(variables)
    for a in "xyz":
        add("momentum", f"L_{a}", f"angular momentum about the system CM {a}, inertial (U&Y Eq. 3)", "N.m.s")
    # Model Exchange: the continuous states are q_*, v_* (x = (q, v), quaternion as four entries);
    # der_* their time derivatives x_dot = (E(q) v, v_dot), P&M Eq. (9)-(10).
    offsets["xdot"] = len(variables)
    rate_unit = {"m": "m/s", "rad": "rad/s", "1": "1/s", "m/s": "m/s2", "rad/s": "rad/s2"}
    for i, (n, (unit, desc)) in enumerate(zip(robot.coordinate_names, q_info)):
        variables.append(Variable(f"der(q_{n})", len(variables), "derivative", f"time derivative of q_{n}",
                                  rate_unit[unit], derivative_of=offsets["q"] + i))
    for i, (n, (unit, desc)) in enumerate(zip(robot.velocity_names, v_info)):
        variables.append(Variable(f"der(v_{n})", len(variables), "derivative", f"time derivative of v_{n}",
                                  rate_unit[unit], derivative_of=offsets["v"] + i))
    offsets["q0"] = len(variables)
    for n, (unit, desc), val in zip(robot.coordinate_names, q_info, home):
        add("fixed", f"q0_{n}", f"initial {desc}", unit, float(val))
    offsets["v0"] = len(variables)
    for n, (unit, desc) in zip(robot.velocity_names, v_info):
        add("fixed", f"v0_{n}", f"initial {desc}", unit, 0.0)
    offsets["p"] = len(variables)
    for b, body in enumerate(bodies):
        k = PARAMS_PER_BODY * b
        kind = "fixed" if used[k] else "constant"
        # no min: the FMU needs m > 0 and min="0.0" would declare 0 valid (checked at
        # exitInitializationMode, one logged error naming the variable)
        add(kind, f"m_{body}", f"mass of {body} (> 0)", "kg", float(params[k]))
        for i, iname in enumerate(_INERTIA_NAMES):
            kind = "fixed" if used[k + 1 + i] else "constant"
            note = "" if kind == "fixed" else " (the model does not depend on it)"
            # No min on any entry: products of inertia may be negative, and a moment must be > 0
            # (FMI's min is inclusive, so min="0" would declare a refused value valid).  The
            # tensor is checked whole at exitInitializationMode: positive definite, triangle
            # inequality (spatial); Izz > 0 (planar, which depends on Izz alone).
            add(kind, f"{iname}_{body}", f"inertia {iname} of {body} about its CM, body frame{note}", "kg.m2",
                float(params[k + 1 + i]))
    offsets["rtol"] = len(variables)
    add("tunable", "rtol", "relative tolerance of the Dormand-Prince 5(4) integrator inside doStep (> 0); "
        "an importer's experiment tolerance replaces it at exitInitializationMode", None, float(rtol))
    offsets["atol"] = len(variables)
    add("tunable", "atol", "absolute tolerance of the integrator (state units, > 0)", None, float(atol))
    offsets["h_max"] = len(variables)
    add("tunable", "h_max", "largest internal step (0: the communication step; the integrator adapts below it)",
        "s", 0.0, minimum=0.0)
    offsets["max_steps"] = len(variables)
    add("tunable", "max_steps", "most internal integrator steps per doStep", None, 100000, "Int32", 1)
    offsets["saturate_inputs"] = len(variables)
    add("tunable", "saturate_inputs", "1: doStep clips each input to its declared min/max (the actuator limits), "
        "as the closed loop does; 0: inputs are applied as given", None, 1, "Int32", 0, 1)

    layout = ModelLayout(robot.name, model_identifier, nq, nv, nu, nb, ne, -1 if robot.planar else 3,
                         variables, offsets)
    layout.dependencies = _initial_dependencies(robot, layout)
    return layout


def _check_shapes(fns, nq, nv, nu, nb, ne) -> None:
    expect = {
        "state_derivative": ([(nq + nv, 1), (nu, 1)], [(nq + nv, 1)]),
        "body_poses": ([(nq, 1)], [(nb, 3), (nb, 9)]),
        "end_effector_poses": ([(nq, 1)], [(ne, 3), (ne, 9)]),
        "momentum": ([(nq, 1), (nv, 1)], [(3, 1), (3, 1)]),
    }
    for name, (ins, outs) in expect.items():
        fn = fns[name]
        got_in = [(fn.size1_in(i), fn.size2_in(i)) for i in range(fn.n_in() - 1)]
        got_out = [(fn.size1_out(i), fn.size2_out(i)) for i in range(fn.n_out())]
        if got_in != ins or got_out != outs:
            raise RuntimeError(f"generated {name}: shapes {got_in} -> {got_out}, the FMU wrapper expects {ins} -> {outs}")


def _initial_dependencies(robot, lay: ModelLayout) -> dict[int, list[int]]:
    """For each output, the parameters its initial value depends on (from the Jacobian
    sparsity of the generated functions); the quaternion is normalized as a whole."""
    fns = robot.symbolic
    o = lay.offsets
    quat = set(range(lay.quat_index, lay.quat_index + 4)) if lay.quat_index >= 0 else set()
    param_vr = [o["p"] + k for k in range(PARAMS_PER_BODY * lay.n_body)]
    is_fixed = {v.vr for v in lay.variables if v.kind == "fixed"}

    def known(q_idx=(), v_idx=(), p_idx=()):
        q_idx = set(q_idx)
        if q_idx & quat:
            q_idx |= quat
        vrs = {o["q0"] + i for i in q_idx} | {o["v0"] + i for i in v_idx}
        vrs |= {param_vr[k] for k in p_idx if param_vr[k] in is_fixed}
        return sorted(vrs)

    deps: dict[int, list[int]] = {}
    for i in range(lay.nq):
        deps[o["q"] + i] = known(q_idx=[i])
    for i in range(lay.nv):
        deps[o["v"] + i] = known(v_idx=[i])
    bp = fns["body_poses"]
    pos_q, pos_p = _jac_deps(bp, 0, 0), _jac_deps(bp, 1, 0)
    rot_q, rot_p = _jac_deps(bp, 0, 1), _jac_deps(bp, 1, 1)
    nb = lay.n_body
    for j in range(3):
        row = j * nb  # spacecraft = body 0, column-major (nb, 3)
        deps[o["r0"] + j] = known(pos_q.get(row, ()), (), pos_p.get(row, ()))
    for i in range(3):
        for j in range(3):
            row = (3 * j + i) * nb  # column-major 3x3 in a row of (nb, 9)
            deps[o["T0"] + 3 * i + j] = known(rot_q.get(row, ()), (), rot_p.get(row, ()))
    ee = fns["end_effector_poses"]
    ee_q, ee_p = _jac_deps(ee, 0, 0), _jac_deps(ee, 1, 0)
    for e in range(lay.n_ee):
        for j in range(3):
            row = j * lay.n_ee + e
            deps[o["ee"] + 3 * e + j] = known(ee_q.get(row, ()), (), ee_p.get(row, ()))
    mom = fns["momentum"]
    for out, key in ((0, "P"), (1, "L")):
        dq, dv, dp = _jac_deps(mom, 0, out), _jac_deps(mom, 1, out), _jac_deps(mom, 2, out)
        for j in range(3):
            deps[o[key] + j] = known(dq.get(j, ()), dv.get(j, ()), dp.get(j, ()))
    return deps


# ------------------------------------------------------------------------------ XML


def _fmt(value) -> str:
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return str(int(value))
    return repr(float(value))


def _units(parent, lay: ModelLayout) -> None:
    used = sorted({v.unit for v in lay.variables if v.unit})
    defs = ET.SubElement(parent, "UnitDefinitions")
    for name in used:
        unit = ET.SubElement(defs, "Unit", name=name)
        exps = _UNITS[name]
        ET.SubElement(unit, "BaseUnit", {k: str(e) for k, e in exps.items()})


def _log_categories(parent) -> None:
    cats = ET.SubElement(parent, "LogCategories")
    for name, desc in LOG_CATEGORIES:
        ET.SubElement(cats, "Category", name=name, description=desc)


def _model_attrs(lay: ModelLayout, description: str, generation_tool: str) -> dict[str, str]:
    return {"modelName": lay.model_identifier, "description": description, "generationTool": generation_tool,
            "variableNamingConvention": "flat"}


def model_description_xml(lay: ModelLayout, version: int, token: str, source_files: list[str],
                          description: str, generation_tool: str) -> bytes:
    """``modelDescription.xml`` for FMI ``version`` (2 or 3)."""
    if version == 2:
        root = ET.Element("fmiModelDescription", {"fmiVersion": "2.0", **_model_attrs(lay, description, generation_tool),
                                                  "guid": token, "numberOfEventIndicators": "0"})
        cs = ET.SubElement(root, "CoSimulation", {
            "modelIdentifier": lay.model_identifier, "needsExecutionTool": "false",
            "canHandleVariableCommunicationStepSize": "true", "canInterpolateInputs": "false",
            "maxOutputDerivativeOrder": "0", "canRunAsynchronuously": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false", "canNotUseMemoryManagementFunctions": "false",
            "canGetAndSetFMUstate": "true", "canSerializeFMUstate": "true",
            "providesDirectionalDerivative": "true"})
        files = ET.SubElement(cs, "SourceFiles")
        for f in source_files:
            ET.SubElement(files, "File", name=f)
        me = ET.Element("ModelExchange", {
            "modelIdentifier": lay.model_identifier, "needsExecutionTool": "false",
            "completedIntegratorStepNotNeeded": "true", "canBeInstantiatedOnlyOncePerProcess": "false",
            "canNotUseMemoryManagementFunctions": "false", "canGetAndSetFMUstate": "true",
            "canSerializeFMUstate": "true", "providesDirectionalDerivative": "true"})
        files = ET.SubElement(me, "SourceFiles")
        for f in source_files:
            ET.SubElement(files, "File", name=f)
        root.insert(0, me)
    else:
        root = ET.Element("fmiModelDescription", {"fmiVersion": "3.0", **_model_attrs(lay, description, generation_tool),
                                                  "instantiationToken": token})
        ET.SubElement(root, "ModelExchange", {
            "modelIdentifier": lay.model_identifier, "needsExecutionTool": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
            "canSerializeFMUState": "true", "providesDirectionalDerivatives": "true",
            "providesAdjointDerivatives": "true", "providesPerElementDependencies": "false",
            "needsCompletedIntegratorStep": "false", "providesEvaluateDiscreteStates": "false"})
        ET.SubElement(root, "CoSimulation", {
            "modelIdentifier": lay.model_identifier, "needsExecutionTool": "false",
            "canBeInstantiatedOnlyOncePerProcess": "false", "canGetAndSetFMUState": "true",
            "canSerializeFMUState": "true", "providesDirectionalDerivatives": "true",
            "providesAdjointDerivatives": "true", "providesPerElementDependencies": "false",
            "canHandleVariableCommunicationStepSize": "true", "maxOutputDerivativeOrder": "0",
            "providesIntermediateUpdate": "false", "mightReturnEarlyFromDoStep": "false",
            "canReturnEarlyAfterIntermediateUpdate": "false", "hasEventMode": "false",
            "providesEvaluateDiscreteStates": "false"})
    _units(root, lay)
    _log_categories(root)
    ET.SubElement(root, "DefaultExperiment", startTime="0", stopTime="15", stepSize="0.001")
    mv = ET.SubElement(root, "ModelVariables")
    for v in lay.variables:
        attrs = {"name": v.name, "valueReference": str(v.vr), "description": v.description,
                 "causality": v.causality, "variability": v.variability}
        if v.initial and v.causality != "input":
            attrs["initial"] = v.initial
        value = {}
        if v.derivative_of is not None:  # FMI 2: 1-based index of the state; FMI 3: its vr
            value["derivative"] = str(v.derivative_of + 1 if version == 2 else v.derivative_of)
        if v.unit:
            value["unit"] = v.unit
        if v.min is not None:
            value["min"] = _fmt(v.min)
        if v.max is not None:
            value["max"] = _fmt(v.max)
        if v.start is not None:
            value["start"] = _fmt(v.start)
        if version == 2:
            sv = ET.SubElement(mv, "ScalarVariable", attrs)
            ET.SubElement(sv, "Real" if v.type == "Float64" else "Integer", value)
        else:
            ET.SubElement(mv, v.type, {**attrs, **value})
    ms = ET.SubElement(root, "ModelStructure")
    outputs = [v for v in lay.variables if v.is_output]

    def ref(vr: int) -> str:  # FMI 2: 1-based index in ModelVariables (= vr + 1); FMI 3: the vr
        return str(vr + 1 if version == 2 else vr)

    derivatives = [v for v in lay.variables if v.is_derivative]
    # derivatives: no dependencies attribute (= may depend on every state and input)
    if version == 2:
        outs = ET.SubElement(ms, "Outputs")
        for v in outputs:  # no direct feedthrough: outputs are functions of the state only
            ET.SubElement(outs, "Unknown", index=ref(v.vr), dependencies="")
        ders = ET.SubElement(ms, "Derivatives")
        for v in derivatives:
            ET.SubElement(ders, "Unknown", index=ref(v.vr))
        inits = ET.SubElement(ms, "InitialUnknowns")
        for v in sorted(outputs + derivatives, key=lambda w: w.vr):
            if v.is_derivative:
                ET.SubElement(inits, "Unknown", index=ref(v.vr))
            else:
                ET.SubElement(inits, "Unknown", index=ref(v.vr),
                              dependencies=" ".join(ref(d) for d in lay.dependencies[v.vr]))
    else:
        for v in outputs:
            ET.SubElement(ms, "Output", valueReference=ref(v.vr), dependencies="")
        for v in derivatives:
            ET.SubElement(ms, "ContinuousStateDerivative", valueReference=ref(v.vr))
        for v in outputs:
            ET.SubElement(ms, "InitialUnknown", valueReference=ref(v.vr),
                          dependencies=" ".join(ref(d) for d in lay.dependencies[v.vr]))
        for v in derivatives:
            ET.SubElement(ms, "InitialUnknown", valueReference=ref(v.vr))
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


def build_description_xml(model_identifier: str, source_files: list[str]) -> bytes:
    """``sources/buildDescription.xml`` (FMI 3.0): what ``fmpy compile`` and other tools build."""
    root = ET.Element("fmiBuildDescription", fmiVersion="3.0")
    bc = ET.SubElement(root, "BuildConfiguration", modelIdentifier=model_identifier)
    sfs = ET.SubElement(bc, "SourceFileSet", language="C99")
    for f in source_files:
        ET.SubElement(sfs, "SourceFile", name=f)
    ET.SubElement(bc, "Library", name="m", external="true", description="the C math library (link with -lm)")
    ET.indent(root, space="  ")
    return b'<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="utf-8") + b"\n"


# ------------------------------------------------------------------------ C config


def _c_string(s: str) -> str:
    return '"' + s.replace("\\", "\\\\").replace('"', '\\"') + '"'


def config_header(lay: ModelLayout, token: str) -> str:
    """``ff_model_config.h``: sizes, value references, kinds, start values and names for the C core."""
    o = lay.offsets
    reals = [v for v in lay.variables if v.type == "Float64"]
    max_steps = lay.by_name()["max_steps"]
    saturate = lay.by_name()["saturate_inputs"]
    if [v.vr for v in reals] != list(range(len(reals))) or max_steps.vr != len(reals) or saturate.vr != len(reals) + 1:
        raise RuntimeError("Float64 variables must come first, numbered from 0, then max_steps, saturate_inputs")
    inputs = [v for v in lay.variables if v.kind == "input"]
    lines = [
        f"/* Generated by fmu/builder.py for robot {lay.robot_name!r}: the FMU's variable layout. Do not edit. */",
        "#ifndef FF_MODEL_CONFIG_H", "#define FF_MODEL_CONFIG_H", "",
        f"#define FF_MODEL_IDENTIFIER {_c_string(lay.model_identifier)}",
        f"#define FF_INSTANTIATION_TOKEN {_c_string(token)}",
        f"#define FF_NQ {lay.nq}", f"#define FF_NV {lay.nv}", f"#define FF_NU {lay.nu}",
        f"#define FF_NBODY {lay.n_body}", f"#define FF_NEE {lay.n_ee}",
        f"#define FF_NEE_ALLOC {max(lay.n_ee, 1)}",
        f"#define FF_QUAT {lay.quat_index}  /* index of the attitude quaternion in q; -1: planar */",
        f"#define FF_N_REAL {len(reals)}",
        f"#define FF_VR_U {o['u']}", f"#define FF_VR_Q {o['q']}", f"#define FF_VR_V {o['v']}",
        f"#define FF_VR_R0 {o['r0']}", f"#define FF_VR_T0 {o['T0']}", f"#define FF_VR_EE {o['ee']}",
        f"#define FF_VR_PLIN {o['P']}", f"#define FF_VR_LANG {o['L']}", f"#define FF_VR_XDOT {o['xdot']}",
        f"#define FF_NY {o['xdot'] - o['r0']}  /* pose, end-effector and momentum outputs, r0 .. L */",
        f"#define FF_VR_Q0 {o['q0']}", f"#define FF_VR_V0 {o['v0']}", f"#define FF_VR_P {o['p']}",
        f"#define FF_VR_RTOL {o['rtol']}", f"#define FF_VR_ATOL {o['atol']}", f"#define FF_VR_HMAX {o['h_max']}",
        f"#define FF_VR_MAX_STEPS {max_steps.vr}", f"#define FF_MAX_STEPS_START {int(max_steps.start)}",
        f"#define FF_VR_SATURATE {saturate.vr}", f"#define FF_SATURATE_START {int(saturate.start)}", "",
        "#ifdef FF_WITH_TABLES",
        "static const double ff_u_limit[FF_NU] = { /* the inputs' declared max (min = -max) */",
        *[f"  {_fmt(v.max)}, /* {v.name} */" for v in inputs],
        "};",
        "static const double ff_start[FF_N_REAL] = {",
    ]
    lines += [f"  {_fmt(0.0 if v.start is None else v.start)}, /* {v.vr}: {v.name} */" for v in reals]
    lines += ["};", "static const unsigned char ff_kind[FF_N_REAL] = {"]
    lines += [f"  {_KINDS[v.kind][3]}, /* {v.vr}: {v.name} */" for v in reals]
    lines += ["};", "static const char* const ff_name[FF_N_REAL] = {"]
    lines += [f"  {_c_string(v.name)}," for v in reals]
    lines += ["};", "#endif", "", "#endif", ""]
    # p must be contiguous and in the order of freeflyer.model.dynamics.mass_parameters
    assert o["rtol"] - o["p"] == PARAMS_PER_BODY * lay.n_body
    assert o["v"] - o["q"] == lay.nq and o["r0"] - o["v"] == lay.nv
    assert o["xdot"] - o["r0"] == 12 + 3 * lay.n_ee + 6 and o["q0"] - o["xdot"] == lay.nq + lay.nv
    return "\n".join(lines)
