"""What the flight-control translations share: the property a component writes and its inputs and
parameters (:mod:`ocp.jsbsim.fcs`, :mod:`ocp.jsbsim.fcs_states`)."""

from __future__ import annotations

from ocp.jsbsim.files import Node
from ocp.jsbsim.properties import Resolver, normalize


def component_property(name: str) -> str:
    """The property a component named ``name`` writes (JSBSim's FGFCSComponent::bind)."""
    if "/" in name:
        return normalize(name)
    return "fcs/" + "".join("-" if ch.isspace() else ch.lower() for ch in name)


def parameter(node: Node | None, resolver: Resolver, default: float):
    """A number or a property reference (FGParameterValue); ``default`` when the element is absent."""
    if node is None:
        return default
    return resolver.value(node.text, node)


def inputs(node: Node, resolver: Resolver) -> list:
    return [resolver.value(inp.text, inp) for inp in node.findall("input")]


def one_input(node: Node, resolver: Resolver):
    inputs = node.findall("input")
    if len(inputs) != 1:
        raise node.error(f"<{node.tag}> takes one <input>, found {len(inputs)}")
    return resolver.value(inputs[0].text, inputs[0])
