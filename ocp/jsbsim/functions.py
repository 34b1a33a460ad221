"""JSBSim ``<function>`` elements as CasADi expressions, operator by operator as FGFunction defines
them: conditionals become ``casadi.if_else`` (or are decided at translation time when their condition
is a constant), comparisons give 1 or 0, ``quotient`` by zero and the logarithms of non-positive
numbers give JSBSim's +/-HUGE_VAL, ``sign(0)`` is +1, ``switch`` rounds its index to the nearest
integer. ``random``, ``urandom`` and any operator not listed are a ModelError naming the element,
file and line.
"""

from __future__ import annotations

import math

import casadi as ca

from ocp.jsbsim.files import Node
from ocp.jsbsim.properties import RADTODEG, Resolver
from ocp.jsbsim.tables import Table

HUGE = 1.0e300  # JSBSim's HUGE_VAL stand-in: finite, so that if_else branches stay finite

IGNORED = ("description",)


def constant(x) -> float | None:
    """The value of ``x`` when it is a number or a constant expression, else None."""
    if isinstance(x, float | int):
        return float(x)
    if isinstance(x, ca.SX | ca.DM) and x.is_constant():
        return float(ca.DM(x))
    return None


def _fold(x):
    c = constant(x)
    return c if c is not None else x


def if_else(condition, then, otherwise):
    """``then`` where ``condition`` is non-zero, else ``otherwise``; decided now for a constant."""
    c = constant(condition)
    if c is not None:
        return then() if c != 0.0 else otherwise()
    return ca.if_else(condition != 0, then(), otherwise())


def _args(node: Node, resolver: Resolver, minimum: int, maximum: int | None = None) -> list:
    children = [c for c in node.children if c.tag not in IGNORED]
    if len(children) < minimum or (maximum is not None and len(children) > maximum):
        want = f"{minimum}" if maximum == minimum else f"{minimum}..{maximum or 'n'}"
        raise node.error(f"<{node.tag}> takes {want} arguments, found {len(children)}")
    return [lambda c=c: translate(c, resolver) for c in children]


def _vals(thunks) -> list:
    return [t() for t in thunks]


def _compare(op):
    def f(a, b):
        ca_, cb_ = constant(a), constant(b)
        if ca_ is not None and cb_ is not None:
            return float(op(ca_, cb_))
        return ca.if_else(op(a, b), 1.0, 0.0)

    return f


_BINARY = {
    "lt": _compare(lambda a, b: a < b),
    "le": _compare(lambda a, b: a <= b),
    "gt": _compare(lambda a, b: a > b),
    "ge": _compare(lambda a, b: a >= b),
    "eq": _compare(lambda a, b: a == b),
    "nq": _compare(lambda a, b: a != b),
    "pow": lambda a, b: a**b,
    "atan2": lambda a, b: ca.atan2(a, b),
    "fmod": lambda a, b: ca.fmod(a, b),
    "quotient": lambda a, b: (
        ca.if_else(b != 0, a / ca.if_else(b != 0, b, 1.0), HUGE)
        if constant(b) is None
        else (a / constant(b) if constant(b) != 0.0 else HUGE)
    ),
}

_UNARY = {
    "abs": ca.fabs,
    "sin": ca.sin,
    "cos": ca.cos,
    "tan": ca.tan,
    "asin": ca.asin,
    "acos": ca.acos,
    "atan": ca.atan,
    "exp": ca.exp,
    "floor": ca.floor,
    "ceil": ca.ceil,
    "toradians": lambda x: x / RADTODEG,
    "todegrees": lambda x: x * RADTODEG,
    "sqrt": lambda x: ca.if_else(x >= 0, ca.sqrt(ca.fmax(x, 0.0)), -HUGE),
    "ln": lambda x: ca.if_else(x > 0, ca.log(ca.fmax(x, 1e-300)), -HUGE),
    "log10": lambda x: ca.if_else(x > 0, ca.log10(ca.fmax(x, 1e-300)), -HUGE),
    "log2": lambda x: ca.if_else(x > 0, ca.log(ca.fmax(x, 1e-300)) / math.log(2.0), -HUGE),
    "sign": lambda x: ca.if_else(x < 0, -1.0, 1.0),
    "integer": lambda x: ca.sign(x) * ca.floor(ca.fabs(x)),
    "fraction": lambda x: x - ca.sign(x) * ca.floor(ca.fabs(x)),
    "not": lambda x: ca.if_else(x != 0, 0.0, 1.0),
}


def _product(values):
    out = 1.0
    for v in values:
        out = out * v
    return out


def _sum(values):
    out = 0.0
    for v in values:
        out = out + v
    return out


def translate(node: Node, resolver: Resolver):
    """The expression of one operation or value element (JSBSim units, as the file computes)."""
    op = node.tag
    if op in ("property", "p"):
        text = node.text.strip()
        if "#" in text or "apply" in node.attrib:
            raise node.error("templated properties ('#', apply=) are not supported")
        return resolver.value(text, node) if text.startswith("-") else resolver.get(text, node)
    if op in ("value", "v"):
        return node.number()
    if op == "pi":
        return math.pi
    if op in ("table", "t"):
        table = Table(node)
        resolver.tables.append(table)
        return table.expression(lambda text, n: resolver.value(text, n))
    if op == "product":
        return _fold(_product(_vals(_args(node, resolver, 1))))
    if op == "sum":
        return _fold(_sum(_vals(_args(node, resolver, 1))))
    if op == "avg":
        values = _vals(_args(node, resolver, 1))
        return _fold(_sum(values) / len(values))
    if op == "difference":
        values = _vals(_args(node, resolver, 1))
        out = values[0]
        for v in values[1:]:
            out = out - v
        return _fold(out)
    if op in ("min", "max"):
        values = _vals(_args(node, resolver, 1))
        out = values[0]
        for v in values[1:]:
            out = ca.fmin(out, v) if op == "min" else ca.fmax(out, v)
        return _fold(out)
    if op in ("and", "or"):
        return _logic(op, _args(node, resolver, 1))
    if op in _BINARY:
        a, b = _vals(_args(node, resolver, 2, 2))
        return _fold(_BINARY[op](a, b))
    if op in _UNARY:
        (a,) = _vals(_args(node, resolver, 1, 1))
        c = constant(a)
        return _fold(_UNARY[op](ca.DM(c) if c is not None else a))
    if op == "ifthen":
        cond, then, otherwise = _args(node, resolver, 3, 3)
        return _fold(if_else(cond(), then, otherwise))
    if op == "switch":
        index, *options = _args(node, resolver, 2)
        return _switch(node, index(), options)
    if op == "interpolate1d":
        x, *rest = _args(node, resolver, 5)
        if len(rest) % 2:
            raise node.error("<interpolate1d> takes x then pairs of breakpoint and value")
        pairs = _vals(rest)
        keys = [constant(k) for k in pairs[0::2]]
        if any(k is None for k in keys):
            raise node.error("<interpolate1d> breakpoints must be constants here")
        from ocp.jsbsim.tables import interpolate

        return _fold(interpolate(x(), keys, pairs[1::2]))
    if op == "function":
        children = [c for c in node.children if c.tag not in IGNORED]
        if len(children) != 1:
            raise node.error(f"a <function> holds one operation, found {len(children)}")
        return translate(children[0], resolver)
    raise node.error(f"the function operation <{op}> is not supported by the translator")


def _logic(op, thunks):
    out = None
    for thunk in thunks:
        v = thunk()
        c = constant(v)
        if c is not None:
            if op == "and" and c == 0.0:
                return 0.0
            if op == "or" and c != 0.0:
                return 1.0
            continue
        term = v != 0
        out = term if out is None else (ca.logic_and(out, term) if op == "and" else ca.logic_or(out, term))
    if out is None:
        return 1.0 if op == "and" else 0.0
    return ca.if_else(out, 1.0, 0.0)


def _switch(node: Node, index, options):
    c = constant(index)
    if c is not None:
        i = int(c + 0.5)
        if c < 0 or i >= len(options):
            raise node.error(f"the switch index {c:g} selects none of the {len(options)} values")
        return options[i]()
    values = _vals(options)
    out = values[-1]
    for i in range(len(values) - 2, -1, -1):
        out = ca.if_else(index < i + 0.5, values[i], out)
    return out
