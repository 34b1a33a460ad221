"""Metrics and mass balance of a JSBSim aircraft, computed the way FGAircraft, FGMassBalance and
FGPropulsion do: the empty aircraft, its point masses and the fuel tanks (contents as loaded, each
tank a point mass plus a solid sphere of its radius), summed about the combined c.g.

JSBSim's structural frame has x aft, y right, z up, in inches; the body frame has x forward, y right,
z down, in feet here (JSBSim units) and metres in the model. The products of inertia in a file are
read with JSBSim's sign convention: by default (``negated_crossproduct_inertia`` not "false") the
tensor's off-diagonal xz element is +ixz, i.e. ``ixz`` is minus the tensor element.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ocp.jsbsim.files import Node
from ocp.jsbsim.units import triplet, value

SLUGTOLB = 32.174049
INCHTOFT = 1.0 / 12.0


@dataclass
class Metrics:
    wingarea: float  # ft^2
    wingspan: float  # ft
    chord: float  # ft
    incidence: float  # rad
    aerorp: tuple  # in, structural frame
    properties: dict  # metrics/... property values
    eyepoint: tuple = (0.0, 0.0, 0.0)  # in, structural frame

    def as_dict(self) -> dict:
        return {"wingarea": self.wingarea, "wingspan": self.wingspan, "chord": self.chord,
                "incidence": self.incidence, "properties": self.properties}  # fmt: skip


def read_metrics(node: Node) -> Metrics:
    def get(tag, unit, default=None):
        child = node.find(tag)
        if child is None:
            if default is None:
                raise node.error(f"the element <{tag}> is missing")
            return default
        return value(child, unit)

    S, b, c = get("wingarea", "FT2"), get("wingspan", "FT"), get("chord", "FT")
    incidence = get("wing_incidence", "RAD", 0.0)
    locations = {}
    for loc in node.findall("location"):
        locations[loc.attrib.get("name", "")] = triplet(loc, "IN")
    if "AERORP" not in locations:
        raise node.error('the <location name="AERORP"> is missing')
    rp = locations["AERORP"]
    eye = locations.get("EYEPOINT", (0.0, 0.0, 0.0))
    vrp = locations.get("VRP", (0.0, 0.0, 0.0))
    ht_area, ht_arm = get("htailarea", "FT2", 0.0), get("htailarm", "FT", 0.0)
    vt_area, vt_arm = get("vtailarea", "FT2", 0.0), get("vtailarm", "FT", 0.0)
    props = {
        "metrics/Sw-sqft": S, "metrics/bw-ft": b, "metrics/cbarw-ft": c,
        "metrics/iw-rad": incidence, "metrics/iw-deg": incidence * 180.0 / np.pi,
        "metrics/Sh-sqft": ht_area, "metrics/lh-ft": ht_arm, "metrics/Sv-sqft": vt_area,
        "metrics/lv-ft": vt_arm,
        "metrics/lh-norm": ht_arm / c if c else 0.0, "metrics/lv-norm": vt_arm / b if b else 0.0,
        "metrics/vbarh-norm": ht_arm * ht_area / (c * S) if c and S else 0.0,
        "metrics/vbarv-norm": vt_arm * vt_area / (b * S) if b and S else 0.0,
    }  # fmt: skip
    for name, (x, y, z) in (("aero-rp", rp), ("eyepoint", eye), ("visualrefpoint", vrp)):
        props.update({f"metrics/{name}-x-in": x, f"metrics/{name}-y-in": y, f"metrics/{name}-z-in": z})
    return Metrics(S, b, c, incidence, rp, props, eye)


def _inertia(node: Node) -> np.ndarray:
    """JSBSim's ReadInertiaMatrix: the body-axis tensor (slug ft^2) from ixx..iyz of ``node``."""
    v = {}
    for key in ("ixx", "iyy", "izz", "ixy", "ixz", "iyz"):
        child = node.find(key)
        v[key] = value(child, "SLUG*FT2") if child is not None else 0.0
    if node.attrib.get("negated_crossproduct_inertia") == "false":
        xy, xz, yz = v["ixy"], -v["ixz"], v["iyz"]
    else:
        xy, xz, yz = -v["ixy"], v["ixz"], -v["iyz"]
    return np.array([[v["ixx"], xy, xz], [xy, v["iyy"], yz], [xz, yz, v["izz"]]])


def structural_to_body(r_in, cg_in) -> np.ndarray:
    """A structural-frame point (in) relative to the c.g. (in), as body axes in ft."""
    return INCHTOFT * np.array([cg_in[0] - r_in[0], r_in[1] - cg_in[1], cg_in[2] - r_in[2]])


def _point_inertia(mass_slug: float, r_in, cg_in) -> np.ndarray:
    x, y, z = structural_to_body(r_in, cg_in)
    m = mass_slug
    return m * np.array([[y * y + z * z, -x * y, -x * z], [-x * y, x * x + z * z, -y * z],
                         [-x * z, -y * z, x * x + y * y]])  # fmt: skip


def _shape_inertia(pm: Node, weight: float) -> np.ndarray:
    form = pm.find("form")
    if form is None:
        return _inertia(pm)
    shape = form.attrib.get("shape", "")
    radius = value(form.find("radius"), "FT") if form.find("radius") is not None else 0.0
    length = value(form.find("length"), "FT") if form.find("length") is not None else 0.0
    m = weight / SLUGTOLB
    if shape == "tube":
        ixx, iyy = m * radius**2, m / 12 * (6 * radius**2 + length**2)
        return np.diag([ixx, iyy, iyy])
    if shape == "cylinder":
        ixx, iyy = m / 2 * radius**2, m / 12 * (3 * radius**2 + length**2)
        return np.diag([ixx, iyy, iyy])
    if shape == "sphere":
        return np.eye(3) * 2 * m * radius**2 / 3
    if shape == "ball":
        return np.eye(3) * 2 * m * radius**2 / 5
    return np.zeros((3, 3))  # JSBSim ignores an unknown shape as well


@dataclass
class MassBalance:
    weight: float  # lbs
    cg: np.ndarray  # in, structural frame
    inertia: np.ndarray  # slug ft^2, body axes, about the c.g.

    @property
    def mass(self) -> float:  # slug
        return self.weight / SLUGTOLB


def read_mass_balance(node: Node, propulsion: Node | None) -> MassBalance:
    """Weight, c.g. and inertia of the loaded aircraft (point masses and the tanks' contents)."""
    empty = value(node.require("emptywt"), "LBS")
    base_cg = None
    for loc in node.findall("location"):
        if loc.attrib.get("name") == "CG":
            base_cg = triplet(loc, "IN")
    if base_cg is None:
        raise node.error('the <location name="CG"> is missing')
    points = []  # (weight lbs, location in, own inertia slug ft^2)
    for pm in node.findall("pointmass"):
        weight = value(pm.require("weight"), "LBS")
        points.append((weight, triplet(pm.require("location"), "IN"), _shape_inertia(pm, weight)))
    for tank in propulsion.findall("tank") if propulsion is not None else []:
        location = triplet(tank.require("location"), "IN")
        contents = value(tank.find("contents"), "LBS") if tank.find("contents") is not None else 0.0
        if tank.find("grain_config") is not None:
            raise tank.error("solid-propellant tanks (<grain_config>) are not supported")
        if contents > 0.0 and tank.find("drain_location") is not None:
            capacity = value(tank.require("capacity"), "LBS")
            drain = triplet(tank.find("drain_location"), "IN")
            f = contents / capacity
            location = tuple(d + f * (loc - d) for d, loc in zip(drain, location, strict=True))
        radius = value(tank.find("radius"), "IN") if tank.find("radius") is not None else 0.0
        factor = tank.find("inertia_factor").number() if tank.find("inertia_factor") is not None else 1.0
        own = np.eye(3) * (contents / SLUGTOLB) * factor * 0.4 * radius**2 / 144.0
        points.append((contents, location, own))
    weight = empty + sum(w for w, _, _ in points)
    moment = empty * np.array(base_cg) + sum((w * np.array(r) for w, r, _ in points), np.zeros(3))
    cg = moment / weight
    J = _inertia(node) + _point_inertia(empty / SLUGTOLB, base_cg, cg)
    for w, r, own in points:
        J = J + _point_inertia(w / SLUGTOLB, r, cg) + own
    return MassBalance(weight, cg, J)
