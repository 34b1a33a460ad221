"""``modelDescription.xml`` of an FMU, FMI 2.0 or 3.0, from a model's named variables.

Value references (shared with the C core, ``ocp_fmu_core.h``): 0 is the time, then the states,
their derivatives ``der(<state>)``, the inputs (the controls), the parameters and the outputs, each
in the model's order. Dependencies in the model structure come from the structural sparsity of the
Jacobians of the dynamics and the outputs.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass

import casadi as ca
import numpy as np

from ocp.core.model import Model
from ocp.fmu.units import derivative_unit, fmi_unit, unit_definition

LOG_CATEGORIES = {
    "logStatusError": "errors: illegal calls, bad values, states the model cannot evaluate",
    "logStatusWarning": "warnings",
    "logStatusDiscard": "a state the model cannot evaluate (the integrator may shorten its step)",
    "logCalls": "every call of an FMI function",
}
IN_FLIGHT_NOTE = "In flight only: no ground reactions, flat non-rotating Earth."


@dataclass(frozen=True)
class FmuVariable:
    name: str
    vr: int
    kind: str  # "time", "state", "derivative", "input", "parameter", "output"
    unit: str | None
    description: str
    start: float | None = None
    lower: float = -math.inf
    upper: float = math.inf
    nominal: float | None = None
    state_vr: int | None = None  # derivatives: the state's value reference


def fmu_variables(model: Model, x0: np.ndarray, u0: np.ndarray, p0: np.ndarray) -> list[FmuVariable]:
    """Every FMU variable in value-reference order, with start values ``x0``, ``u0``, ``p0`` (SI)."""
    out = [FmuVariable("time", 0, "time", "s", "simulation time")]
    taken = {"time"}

    def unique(name: str, kind: str) -> str:
        final = name if name not in taken else f"{kind}.{name}"
        taken.add(final)
        return final

    nx = len(model.states)
    for i, v in enumerate(model.states.variables):
        out.append(
            FmuVariable(unique(v.name, "state"), 1 + i, "state", fmi_unit(v.unit), v.description, float(x0[i]),
                        v.lower, v.upper, v.nominal)
        )  # fmt: skip
    for i, v in enumerate(model.states.variables):
        out.append(
            FmuVariable(unique(f"der({v.name})", "derivative"), 1 + nx + i, "derivative",
                        derivative_unit(fmi_unit(v.unit)), f"time derivative of {v.name}", state_vr=1 + i)
        )  # fmt: skip
    base = 1 + 2 * nx
    for i, v in enumerate(model.controls.variables):
        out.append(
            FmuVariable(unique(v.name, "input"), base + i, "input", fmi_unit(v.unit), v.description,
                        float(u0[i]), v.lower, v.upper, v.nominal)
        )  # fmt: skip
    base += len(model.controls)
    for i, v in enumerate(model.parameters.variables):
        out.append(
            FmuVariable(unique(v.name, "parameter"), base + i, "parameter", fmi_unit(v.unit), v.description,
                        float(p0[i]), v.lower, v.upper, v.nominal)
        )  # fmt: skip
    base += len(model.parameters)
    for i, v in enumerate(model.outputs.variables):
        out.append(
            FmuVariable(unique(v.name, "output"), base + i, "output", fmi_unit(v.unit), v.description,
                        nominal=v.nominal)
        )  # fmt: skip
    return out


def dependencies(model: Model) -> dict[str, list[list[int]]]:
    """Structural dependencies: for each derivative and output the positions in ``[x; u]`` (key
    ``"run"``) and in ``[x; u; p]`` (key ``"initial"``) it depends on, derivatives first."""
    sym = ca.SX
    x = sym.sym("x", len(model.states))
    u = sym.sym("u", len(model.controls))
    p = sym.sym("p", len(model.parameters))
    f = ca.vertcat(model.dynamics(x, u, p), model.output_function(x, u, p))
    pattern = ca.jacobian(f, ca.vertcat(x, u, p)).sparsity()
    rows, cols = pattern.get_triplet()
    n_run = len(model.states) + len(model.controls)
    initial: list[list[int]] = [[] for _ in range(f.numel())]
    for r, c in zip(rows, cols, strict=True):
        initial[r].append(c)
    for deps in initial:
        deps.sort()
    return {"initial": initial, "run": [[c for c in deps if c < n_run] for deps in initial]}


def model_description(
    model: Model,
    variables: list[FmuVariable],
    *,
    fmi_version: int,
    identifier: str,
    guid: str,
    kinds: tuple[str, ...],
    dt: float,
    sources: list[str],
    generated: str,
    tool: str,
    duration: float,
) -> str:
    """The XML text."""
    v3 = fmi_version == 3
    root = ET.Element("fmiModelDescription")
    root.set("fmiVersion", "3.0" if v3 else "2.0")
    root.set("modelName", model.name)
    root.set("instantiationToken" if v3 else "guid", guid)
    parts = [
        model.description.rstrip("."),
        f"Source: {model.source.rstrip('.')}" if model.source else "",
        IN_FLIGHT_NOTE,
    ]
    text = ". ".join(p for p in parts if p)
    root.set("description", text)
    root.set("generationTool", tool)
    root.set("generationDateAndTime", generated)
    root.set("variableNamingConvention", "structured" if any("." in v.name for v in variables) else "flat")
    if not v3:
        root.set("numberOfEventIndicators", "0")
    if "me" in kinds:
        me = ET.SubElement(root, "ModelExchange", modelIdentifier=identifier)
        if v3:
            me.set("needsCompletedIntegratorStep", "false")
        else:
            me.set("completedIntegratorStepNotNeeded", "true")
            _source_files(me, sources)
    if "cs" in kinds:
        cs = ET.SubElement(root, "CoSimulation", modelIdentifier=identifier)
        cs.set("canHandleVariableCommunicationStepSize", "true")
        if v3:
            cs.set("fixedInternalStepSize", repr(float(dt)))
        else:
            cs.set("canInterpolateInputs", "false")
            cs.set("maxOutputDerivativeOrder", "0")
            _source_files(cs, sources)
    units = ET.SubElement(root, "UnitDefinitions")
    for name in sorted({v.unit for v in variables if v.unit}):
        unit = ET.SubElement(units, "Unit", name=name)
        base, displays = unit_definition(name)
        ET.SubElement(unit, "BaseUnit", base)
        for d in displays:
            ET.SubElement(unit, "DisplayUnit", d)
    logs = ET.SubElement(root, "LogCategories")
    for name, what in LOG_CATEGORIES.items():
        ET.SubElement(logs, "Category", name=name, description=what)
    ET.SubElement(
        root, "DefaultExperiment", startTime="0.0", stopTime=repr(float(duration)), stepSize=repr(float(dt))
    )
    _variables(ET.SubElement(root, "ModelVariables"), variables, v3)
    _structure(ET.SubElement(root, "ModelStructure"), model, variables, v3)
    ET.indent(root, space="  ")
    return '<?xml version="1.0" encoding="UTF-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _source_files(parent: ET.Element, sources: list[str]) -> None:
    files = ET.SubElement(parent, "SourceFiles")
    for name in sources:
        ET.SubElement(files, "File", name=name)


CAUSALITY = {
    "time": ("independent", "continuous", None),
    "state": ("local", "continuous", "exact"),
    "derivative": ("local", "continuous", "calculated"),
    "input": ("input", "continuous", None),
    "parameter": ("parameter", "fixed", "exact"),
    "output": ("output", "continuous", "calculated"),
}


def _variables(parent: ET.Element, variables: list[FmuVariable], v3: bool) -> None:
    for v in variables:
        causality, variability, initial = CAUSALITY[v.kind]
        attrs = {"name": v.name, "valueReference": str(v.vr)}
        if v.description:
            attrs["description"] = v.description
        attrs["causality"] = causality
        attrs["variability"] = variability
        if (initial and v.kind != "output") or (initial and v3):
            attrs["initial"] = initial
        if v.kind == "output" and not v3:
            attrs.pop("initial", None)  # FMI 2.0: "calculated" is the default of outputs
        real = {}
        if v.unit:
            real["unit"] = v.unit
        if v.nominal is not None and v.nominal > 0:
            real["nominal"] = repr(float(v.nominal))
        if math.isfinite(v.lower):
            real["min"] = repr(float(v.lower))
        if math.isfinite(v.upper):
            real["max"] = repr(float(v.upper))
        if v.start is not None:
            real["start"] = repr(float(v.start))
        if v.state_vr is not None:
            real["derivative"] = str(v.state_vr if v3 else v.state_vr + 1)  # FMI 2.0: 1-based index
        if v3:
            ET.SubElement(parent, "Float64", {**attrs, **real})
        else:
            sv = ET.SubElement(parent, "ScalarVariable", attrs)
            ET.SubElement(sv, "Real", real)


def _structure(parent: ET.Element, model: Model, variables: list[FmuVariable], v3: bool) -> None:
    deps = dependencies(model)
    nx = len(model.states)
    knowns_run = [v for v in variables if v.kind in ("state", "input")]
    knowns_initial = [v for v in variables if v.kind in ("state", "input", "parameter")]
    derivs = [v for v in variables if v.kind == "derivative"]
    outputs = [v for v in variables if v.kind == "output"]

    def ref(v: FmuVariable) -> str:
        return str(v.vr if v3 else v.vr + 1)  # FMI 2.0 refers to 1-based positions in ModelVariables

    def deps_text(row: int, key: str, knowns: list[FmuVariable]) -> str:
        return " ".join(ref(knowns[c]) for c in deps[key][row])

    if v3:
        for i, v in enumerate(outputs):
            ET.SubElement(
                parent, "Output", valueReference=ref(v), dependencies=deps_text(nx + i, "run", knowns_run)
            )
        for i, v in enumerate(derivs):
            ET.SubElement(
                parent, "ContinuousStateDerivative", valueReference=ref(v),
                dependencies=deps_text(i, "run", knowns_run),
            )  # fmt: skip
        for i, v in sorted(
            [(nx + i, v) for i, v in enumerate(outputs)] + list(enumerate(derivs)), key=lambda t: t[1].vr
        ):
            ET.SubElement(parent, "InitialUnknown", valueReference=ref(v),
                          dependencies=deps_text(i, "initial", knowns_initial))  # fmt: skip
        return
    out_el = ET.SubElement(parent, "Outputs")
    for i, v in enumerate(outputs):
        ET.SubElement(out_el, "Unknown", index=ref(v), dependencies=deps_text(nx + i, "run", knowns_run))
    der_el = ET.SubElement(parent, "Derivatives")
    for i, v in enumerate(derivs):
        ET.SubElement(der_el, "Unknown", index=ref(v), dependencies=deps_text(i, "run", knowns_run))
    init_el = ET.SubElement(parent, "InitialUnknowns")
    rows = sorted(
        [(nx + i, v) for i, v in enumerate(outputs)] + list(enumerate(derivs)), key=lambda t: t[1].vr
    )
    for i, v in rows:
        ET.SubElement(init_el, "Unknown", index=ref(v), dependencies=deps_text(i, "initial", knowns_initial))
