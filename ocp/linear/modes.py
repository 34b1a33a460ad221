"""Modal analysis of a linear model: eigenvalues, eigenvectors, mode names, textbook approximations.

Each eigenvalue (one of each complex pair, the one with positive imaginary part) is named from its
eigenvector: every component is divided by its state's nominal scale (airspeed by the trim speed) and
the squared magnitudes are summed over groups of states:

* longitudinal ``V, alpha, q, theta``: oscillatory -> ``short_period`` if ``alpha, q`` dominate
  ``V, theta``, ``phugoid`` otherwise; real -> the same test, with the note ``"real"`` (an aperiodic
  root where the oscillation used to be, e.g. the F-16 with a c.g. far aft);
* lateral ``beta, p, r, phi``: oscillatory -> ``dutch_roll``; real -> ``roll`` if ``p`` dominates
  ``phi``, ``spiral`` if ``phi`` dominates, ``other`` (note) if sideslip dominates both;
* a model's own states (engine power) -> ``engine``; altitude ``h`` (real roots) -> ``height``;
* states that feed nothing back (``psi``, ``north``, ``east``) are left out of the content, so a
  mode's name does not change when they are kept; their own zero roots are ``heading`` (``psi``)
  and ``other`` (position).

When two modes get the same name of a pair (two oscillatory longitudinal modes both looking like a
short period), the faster keeps ``short_period`` and the slower becomes ``phugoid``; likewise for
``roll``/``spiral``. Any further duplicate is called ``other`` with a note.

Beside the exact values, :func:`approximations` gives the textbook approximations (short period
from the ``alpha, q`` block, Lanchester's phugoid, Dutch roll from the ``beta, r`` block, roll from
``L'_p``, spiral from the primed derivatives), labelled as approximations.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ocp.core.errors import InputError, UnknownNameError
from ocp.physics.atmosphere import G0

LONGITUDINAL = ("V", "alpha", "q", "theta")
LATERAL = ("beta", "p", "r", "phi")
KINEMATIC = ("psi", "north", "east")
MODE_NAMES = (
    "short_period",
    "phugoid",
    "dutch_roll",
    "roll",
    "spiral",
    "engine",
    "heading",
    "height",
    "other",
)
ZERO = 1e-10  # |eigenvalue| (1/s) treated as a zero root


@dataclass
class Mode:
    """One mode: eigenvalue (1/s) and the derived figures (SI); ``None`` where one does not apply."""

    name: str
    eigenvalue: complex
    eigenvector: dict[str, complex]
    content: dict[str, float]
    note: str = ""

    @property
    def oscillatory(self) -> bool:
        return abs(self.eigenvalue.imag) > ZERO

    @property
    def natural_frequency(self) -> float:
        return abs(self.eigenvalue)

    @property
    def damping_ratio(self) -> float | None:
        wn = abs(self.eigenvalue)
        if wn < ZERO:
            return None
        return -self.eigenvalue.real / wn

    @property
    def damped_frequency(self) -> float:
        return abs(self.eigenvalue.imag)

    @property
    def period_s(self) -> float | None:
        return 2 * math.pi / abs(self.eigenvalue.imag) if self.oscillatory else None

    @property
    def time_constant_s(self) -> float | None:
        sigma = self.eigenvalue.real
        return 1.0 / abs(sigma) if abs(sigma) > ZERO else None

    @property
    def stable(self) -> bool:
        return self.eigenvalue.real < 0

    @property
    def time_to_half_s(self) -> float | None:
        sigma = self.eigenvalue.real
        return math.log(2) / -sigma if sigma < -ZERO else None

    @property
    def time_to_double_s(self) -> float | None:
        sigma = self.eigenvalue.real
        return math.log(2) / sigma if sigma > ZERO else None

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "eigenvalue": [self.eigenvalue.real, self.eigenvalue.imag],
            "natural_frequency": self.natural_frequency,
            "damping_ratio": self.damping_ratio,
            "damped_frequency": self.damped_frequency,
            "period_s": self.period_s,
            "time_constant_s": self.time_constant_s,
            "time_to_half_s": self.time_to_half_s,
            "time_to_double_s": self.time_to_double_s,
            "stable": self.stable,
            "oscillatory": self.oscillatory,
            "content": self.content,
            "eigenvector": {k: [v.real, v.imag] for k, v in self.eigenvector.items()},
            "note": self.note,
        }


@dataclass
class ModalAnalysis:
    """The modes of a linear model (units: 1/s, rad/s, s) and the textbook approximations."""

    model: str
    states: list[str]
    modes: list[Mode]
    approximations: dict = field(default_factory=dict)

    def __iter__(self):
        return iter(self.modes)

    def __len__(self) -> int:
        return len(self.modes)

    def names(self) -> list[str]:
        return [m.name for m in self.modes]

    def get(self, name: str) -> Mode:
        """The first mode called ``name``."""
        for m in self.modes:
            if m.name == name:
                return m
        raise UnknownNameError("mode", name, self.names())

    def __contains__(self, name: object) -> bool:
        return any(m.name == name for m in self.modes)

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "states": self.states,
            "modes": [m.to_dict() for m in self.modes],
            "approximations": self.approximations,
        }

    def report(self) -> str:
        lines = [f"{self.model} modes ({', '.join(self.states)}):"]
        lines.append(f"  {'mode':<14} {'eigenvalue':>24} {'wn rad/s':>9} {'zeta':>8} {'period s':>9} "
                     f"{'T s':>9}  stable")  # fmt: skip
        for m in self.modes:
            ev = f"{m.eigenvalue.real:.4g} {'+' if m.eigenvalue.imag >= 0 else '-'} {abs(m.eigenvalue.imag):.4g}j"
            lines.append(
                f"  {m.name:<14} {ev:>24} {m.natural_frequency:9.4g} {_fmt(m.damping_ratio):>8} "
                f"{_fmt(m.period_s):>9} {_fmt(m.time_constant_s):>9}  {'yes' if m.stable else 'NO'}"
                + (f"  ({m.note})" if m.note else "")
            )
        if self.approximations:
            lines.append("  textbook approximations:")
            for name, a in self.approximations.items():
                lines.append(f"    {name:<14} eigenvalue {a['eigenvalue'][0]:.4g} {a['eigenvalue'][1]:+.4g}j"
                             f"  ({a['method']})")  # fmt: skip
        return "\n".join(lines)

    __str__ = report


def _fmt(v) -> str:
    return "-" if v is None else f"{v:.4g}"


def scales(linear) -> dict[str, float]:
    """The scale each state's eigenvector component is divided by: its nominal magnitude, with the
    airspeed scaled by the trim speed."""
    out = {n: float(linear.nominal.get(n, 1.0)) or 1.0 for n in linear.states}
    if "V" in out and linear.x0.get("V"):
        out["V"] = abs(linear.x0["V"])
    return out


def modes(linear, *, keep_all: bool = False, approximations: bool = True) -> ModalAnalysis:
    """Modes of ``linear`` (a :class:`~ocp.linear.linearization.LinearModel`). By default the states ``north,
    east, h, psi`` are dropped first (the textbook convention) and a model's own states kept;
    ``keep_all=True`` analyses every state of ``linear``."""
    lin = linear if keep_all else linear.reduce(position=False, heading=False, model_states=True)
    if not lin.states:
        raise InputError("modes: the linear model has no states")
    n = len(lin.states)
    # psi, north, east feed nothing back in the wind layout: they only
    # add zero roots; the other roots come from the block of the remaining states
    kinematic = _kinematic_states(lin)
    dynamic = [i for i in range(n) if i not in kinematic]
    picked = []
    if dynamic:
        values, vd = np.linalg.eig(lin.A[np.ix_(dynamic, dynamic)])
        for k, lam in enumerate(values):
            if lam.imag < -ZERO:
                continue
            lam = complex(lam.real, 0.0) if abs(lam.imag) <= ZERO else complex(lam)
            vec = np.zeros(n, dtype=complex)
            vec[dynamic] = vd[:, k]
            if kinematic and abs(lam) > ZERO:
                a_kk = lin.A[np.ix_(kinematic, kinematic)]
                rhs = lin.A[np.ix_(kinematic, dynamic)] @ vd[:, k]
                vec[kinematic] = np.linalg.solve(lam * np.eye(len(kinematic)) - a_kk, rhs)
            picked.append((lam, vec, True))
    for i in kinematic:
        vec = np.zeros(n, dtype=complex)
        vec[i] = 1.0
        picked.append((0j, vec, False))
    scale = np.array([scales(lin)[s] for s in lin.states])
    dyn_mask = np.array([i in dynamic for i in range(n)])
    result = [_identify(lam, vec, lin, scale, dyn_mask) if has_dyn else _kinematic_mode(lin, vec)
              for lam, vec, has_dyn in picked]  # fmt: skip
    _resolve(result)
    result.sort(key=lambda m: (MODE_NAMES.index(m.name), -abs(m.eigenvalue)))
    approx = approximate(lin) if approximations else {}
    return ModalAnalysis(lin.model, list(lin.states), result, approx)


def _kinematic_states(lin) -> list[int]:
    """Indices of psi, north, east when no other state's derivative depends on them (they only add
    neutral roots: an aircraft flies the same way whatever its heading and position)."""
    names = lin.states
    cand = [i for i, s in enumerate(names) if s in KINEMATIC]
    others = [i for i in range(len(names)) if i not in cand]
    if not cand or not others:
        return cand
    coupled = np.any(lin.A[np.ix_(others, cand)] != 0.0, axis=0)
    return [i for i, c in zip(cand, coupled, strict=True) if not c]


def _kinematic_mode(lin, vec: np.ndarray) -> Mode:
    name = lin.states[int(np.argmax(np.abs(vec)))]
    eigenvector = {s: complex(v) for s, v in zip(lin.states, vec, strict=True)}
    if name == "psi":
        return Mode("heading", 0j, eigenvector, {name: 1.0}, note="zero root: heading is neutral")
    return Mode("other", 0j, eigenvector, {name: 1.0}, note=f"zero root: position ({name}) is neutral")


def _identify(lam: complex, vec: np.ndarray, lin, scale: np.ndarray, dyn: np.ndarray) -> Mode:
    states = lin.states
    w = np.where(dyn, np.abs(vec) / scale, 0.0)
    eigenvector = {n: complex(v) for n, v in zip(states, vec, strict=True)}
    energy = w**2 / np.sum(w**2)
    content = {n: float(e) for n, e, d in zip(states, energy, dyn, strict=True) if d}

    def group(names):
        return sum(content.get(n, 0.0) for n in names)

    extra = [n for n in lin.extra_states if n in states]
    groups = {"longitudinal": group(LONGITUDINAL), "lateral": group(LATERAL), "engine": group(extra)}
    oscillatory = abs(lam.imag) > ZERO
    if not oscillatory:
        groups["height"] = group(("h",))
    other = 1.0 - sum(groups.values()) - (0.0 if not oscillatory else group(("h",)))
    groups["other"] = max(other, 0.0)
    kind = max(groups, key=groups.get)
    note = "" if oscillatory else "real"
    if kind == "engine":  # the model's own states: say which one (an engine's, or a lag of a model)
        dominant = max(extra, key=lambda n: content.get(n, 0.0))
        return Mode("engine", lam, eigenvector, content, note=f"mostly {dominant}")
    if kind == "height":
        return Mode("height", lam, eigenvector, content)
    if kind == "other":
        return Mode("other", lam, eigenvector, content, note="content outside the rigid-body groups")
    if kind == "longitudinal":
        sp = group(("alpha", "q"))
        ph = group(("V", "theta"))
        name = "short_period" if sp > ph else "phugoid"
        if not oscillatory:
            note = "real: aperiodic root with " + name.replace("_", " ") + " content"
        return Mode(name, lam, eigenvector, content, note=note)
    # lateral
    if oscillatory:
        return Mode("dutch_roll", lam, eigenvector, content)
    p, phi, beta = content.get("p", 0.0), content.get("phi", 0.0), content.get("beta", 0.0)
    if beta > p + phi:
        return Mode("other", lam, eigenvector, content, note="real lateral root dominated by sideslip")
    return Mode("roll" if p > phi else "spiral", lam, eigenvector, content)


def _resolve(result: list[Mode]) -> None:
    """Settle duplicate names of the pairs (short_period, phugoid) and (roll, spiral) by speed."""
    for fast, slow, oscillatory in (("short_period", "phugoid", True), ("roll", "spiral", False)):
        members = [m for m in result if m.name in (fast, slow) and m.oscillatory == oscillatory]
        if len(members) != 2 or members[0].name != members[1].name:
            continue
        a, b = sorted(members, key=lambda m: -abs(m.eigenvalue))
        a.name, b.name = fast, slow
    seen: dict[str, int] = {}
    for m in sorted(result, key=lambda m: -abs(m.eigenvalue)):
        if m.name in ("other", "engine", "heading", "height"):
            continue
        if m.name in seen:
            m.note = (
                m.note + "; " if m.note else ""
            ) + f"a second root with {m.name.replace('_', ' ')} content"
            m.name = "other"
        else:
            seen[m.name] = 1


def approximate(lin) -> dict:
    """Textbook approximations of the classical modes from entries of ``lin.A`` (labelled)."""
    out = {}
    s = lin.states

    def a(row, col):
        return float(lin.A[s.index(row), s.index(col)]) if row in s and col in s else 0.0

    def entry(lam: complex, method: str) -> dict:
        wn = abs(lam)
        return {
            "eigenvalue": [lam.real, lam.imag],
            "natural_frequency": wn,
            "damping_ratio": (-lam.real / wn) if wn > ZERO else None,
            "method": method,
            "approximation": True,
        }

    if "alpha" in s and "q" in s:
        block = np.array([[a("alpha", "alpha"), a("alpha", "q")], [a("q", "alpha"), a("q", "q")]])
        lam = max(np.linalg.eigvals(block).astype(complex), key=lambda z: z.imag)
        out["short_period"] = entry(complex(lam), "approximation: eigenvalues of the (alpha, q) block of A")
    V0 = lin.x0.get("V")
    if V0:
        wn = math.sqrt(2.0) * G0 / V0
        zeta = -a("V", "V") / (2.0 * wn)
        lam = complex(-zeta * wn, wn * math.sqrt(max(1 - zeta**2, 0.0)))
        out["phugoid"] = entry(
            lam,
            "approximation: Lanchester, wn = sqrt(2) g / V0; damping zeta = -X_u / (2 wn), X_u = dV_dot/dV",
        )
    if "beta" in s and "r" in s:
        block = np.array([[a("beta", "beta"), a("beta", "r")], [a("r", "beta"), a("r", "r")]])
        lam = max(np.linalg.eigvals(block).astype(complex), key=lambda z: z.imag)
        out["dutch_roll"] = entry(complex(lam), "approximation: eigenvalues of the (beta, r) block of A")
    if "p" in s:
        out["roll"] = entry(complex(a("p", "p"), 0.0), "approximation: L'_p (single degree of freedom)")
    if V0 and all(n in s for n in ("beta", "p", "r")):
        Lb, Lp, Lr = a("p", "beta"), a("p", "p"), a("p", "r")
        Nb, Np, Nr = a("r", "beta"), a("r", "p"), a("r", "r")
        den = Lp * Nb - Lb * Np
        if abs(den) > ZERO:
            lam = G0 / V0 * (Lb * Nr - Nb * Lr) / den
            out["spiral"] = entry(
                complex(lam, 0.0),
                "approximation: (g/V)(L'_beta N'_r - N'_beta L'_r)/(L'_p N'_beta - L'_beta N'_p)",
            )
    return out
