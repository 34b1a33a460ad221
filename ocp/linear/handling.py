"""Handling-quality levels of MIL-F-8785C from the modes of a linear model.

The thresholds live in ``ocp/linear/mil_f_8785c.json`` with the paragraph each comes from:

* 3.2.1.2 phugoid damping; 3.2.2.1.2 short-period damping (Table IV); 3.2.2.1.1 short-period
  frequency against n/alpha (the control anticipation parameter of Figures 1-3);
* 3.3.1.1 Dutch roll damping, damping times frequency and frequency (Table VI); 3.3.1.2 roll-mode
  time constant (Table VII); 3.3.1.3 spiral time to double amplitude (Table VIII).

Each criterion reports the level met (1 best, 3 worst; 4 means worse than Level 3), the values
checked and the paragraph. The aircraft class (I, II-C, II-L, III, IV; "II" is read as II-L) and the
flight-phase category (A, B, C) come from the caller, or from the model's ``handling_class`` and
``flight_phase_category`` attributes.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from functools import lru_cache
from importlib import resources

from ocp.core.errors import InputError, UnknownNameError, shorten


@lru_cache(maxsize=1)
def specification() -> dict:
    return json.loads(resources.files("ocp.linear").joinpath("mil_f_8785c.json").read_text())


def check_class_and_category(aircraft_class: str | None, category: str | None) -> None:
    """Check a MIL-F-8785C aircraft class and flight-phase category given (None: not given)."""
    if aircraft_class is not None:
        _check(aircraft_class, "A")
    if category is not None:
        _check("I", category)


def _check(aircraft_class: str, category: str) -> tuple[str, str]:
    spec = specification()
    cls = spec["class_aliases"].get(str(aircraft_class), str(aircraft_class))
    if cls not in spec["classes"]:
        raise UnknownNameError(
            "aircraft class", shorten(str(aircraft_class)), spec["classes"] + list(spec["class_aliases"])
        )
    cat = str(category).upper()
    if cat not in spec["categories"]:
        raise UnknownNameError("flight-phase category", shorten(str(category)), spec["categories"])
    return cls, cat


#: the modes with a criterion of their own
JUDGED_MODES = ("short_period", "phugoid", "dutch_roll", "roll", "spiral")


@dataclass
class HandlingQualities:
    """Levels per criterion (MIL-F-8785C) for one aircraft class and flight-phase category."""

    aircraft_class: str
    category: str
    criteria: list[dict] = field(default_factory=list)

    @property
    def worst_level(self) -> int | None:
        levels = [c["level"] for c in self.criteria if c["level"] is not None]
        return max(levels) if levels else None

    def level(self, criterion: str) -> int | None:
        for c in self.criteria:
            if c["criterion"] == criterion:
                return c["level"]
        raise UnknownNameError("handling criterion", criterion, [c["criterion"] for c in self.criteria])

    def report(self) -> str:
        """The level of every criterion, with the paragraph of MIL-F-8785C it comes from."""
        lines = [
            f"MIL-F-8785C class {self.aircraft_class}, category {self.category}: worst level "
            f"{_level_text(self.worst_level)}"
        ]
        for c in self.criteria:
            if c["level"] is None:
                shown = "not judged: " + c["values"].get("note", "no criterion applies")
            else:
                shown = f"level {_level_text(c['level'])}"
            lines.append(f"  {c['criterion']:<24} {shown}  ({c['paragraph']})")
        return "\n".join(lines)

    __str__ = report

    def to_dict(self) -> dict:
        return {
            "specification": "MIL-F-8785C",
            "aircraft_class": self.aircraft_class,
            "category": self.category,
            "worst_level": self.worst_level,
            "criteria": self.criteria,
        }


def _level_text(level: int | None) -> str:
    return "4 (worse than Level 3)" if level == 4 else str(level)


def phugoid_level(damping: float, time_to_double_s: float | None = None) -> int:
    """3.2.1.2: Level 1 zeta >= 0.04, Level 2 zeta >= 0, Level 3 time to double >= 55 s."""
    lv = specification()["phugoid"]["levels"]
    if damping >= lv["1"]["min_damping"]:
        return 1
    if damping >= lv["2"]["min_damping"]:
        return 2
    if time_to_double_s is not None and time_to_double_s >= lv["3"]["min_time_to_double_s"]:
        return 3
    return 4


def short_period_damping_level(damping: float, category: str) -> int:
    """3.2.2.1.2 (Table IV)."""
    table = specification()["short_period_damping"]["by_category"][_check("I", category)[1]]
    for level in ("1", "2", "3"):
        lo, hi = table[level]
        if damping >= lo and (hi is None or damping <= hi):
            return int(level)
    return 4


def short_period_frequency_level(
    frequency: float, n_alpha: float, category: str, aircraft_class: str = "I"
) -> int:
    """3.2.2.1.1: omega_sp^2/(n/alpha) within the bounds of Figures 1-3 and omega_sp above the
    minimum (Categories A, C). Outside Level 2 gives Level 3 (the figures bound no Level 3)."""
    cls, cat = _check(aircraft_class, category)
    if n_alpha <= 0:
        raise InputError(f"short-period frequency criterion: n/alpha must be positive, got {n_alpha:g}")
    cap = frequency**2 / n_alpha
    table = specification()["short_period_frequency"]["by_category"][cat]
    for level in ("1", "2"):
        lo, hi = table[level]["cap"]
        wmin = table[level]["min_frequency"]
        if isinstance(wmin, dict):
            wmin = wmin[cls]
        if lo <= cap <= hi and (wmin is None or frequency >= wmin):
            return int(level)
    return 3


def dutch_roll_level(damping: float, frequency: float, category: str, aircraft_class: str) -> int:
    """3.3.1.1 (Table VI): minimum zeta_d, zeta_d omega_d and omega_d."""
    cls, cat = _check(aircraft_class, category)
    levels = specification()["dutch_roll"]["levels"]
    for level in ("1", "2", "3"):
        row = levels[level]["all"] if "all" in levels[level] else levels[level][cat][cls]
        zmin, zwmin, wmin = row
        if damping >= zmin and (zwmin is None or damping * frequency >= zwmin) and frequency >= wmin:
            return int(level)
    return 4


def roll_level(time_constant_s: float, category: str, aircraft_class: str) -> int:
    """3.3.1.2 (Table VII): maximum roll-mode time constant."""
    cls, cat = _check(aircraft_class, category)
    limits = specification()["roll"]["max_time_constant_s"][cat][cls]
    for level, limit in enumerate(limits, start=1):
        if time_constant_s <= limit:
            return level
    return 4


def spiral_level(eigenvalue_real: float, category: str) -> int:
    """3.3.1.3 (Table VIII): a stable spiral is Level 1; an unstable one by its time to double."""
    cat = _check("I", category)[1]
    if eigenvalue_real <= 0:
        return 1
    t2 = math.log(2) / eigenvalue_real
    for level, limit in enumerate(specification()["spiral"]["min_time_to_double_s"][cat], start=1):
        if t2 >= limit:
            return level
    return 4


def handling_qualities(
    analysis, n_alpha: float | None = None, aircraft_class: str | None = None,
    category: str | None = None, model=None,
) -> HandlingQualities:  # fmt: skip
    """Levels of the modes in ``analysis`` (a :class:`~ocp.linear.modes.ModalAnalysis`).

    ``n_alpha``: steady normal load factor per radian of angle of attack (for 3.2.2.1.1; without it
    that criterion is left out). ``aircraft_class``/``category`` default to the model's
    ``handling_class``/``flight_phase_category``; without either an InputError asks for them.
    """
    if model is not None:
        aircraft_class = aircraft_class or model.handling_class
        category = category or model.flight_phase_category
    if aircraft_class is None or category is None:
        raise InputError(
            "handling qualities need an aircraft class (I, II-C, II-L, III, IV) and a flight-phase "
            "category (A, B, C); give them or declare handling_class/flight_phase_category on the model"
        )
    cls, cat = _check(aircraft_class, category)
    spec = specification()
    rows: list[dict] = []

    def add(criterion, paragraph, level, values, mode=None):
        rows.append({"criterion": criterion, "paragraph": paragraph, "level": level, "values": values,
                     "mode_present": mode is not None})  # fmt: skip

    names = analysis.names()
    if "short_period" in names:
        sp = analysis.get("short_period")
        if sp.oscillatory:
            add(
                "short_period_damping",
                spec["short_period_damping"]["paragraph"],
                short_period_damping_level(sp.damping_ratio, cat),
                {"damping_ratio": sp.damping_ratio},
                sp,
            )
            if n_alpha is not None:
                add(
                    "short_period_frequency",
                    spec["short_period_frequency"]["paragraph"],
                    short_period_frequency_level(sp.natural_frequency, n_alpha, cat, cls),
                    {
                        "natural_frequency": sp.natural_frequency,
                        "n_alpha": n_alpha,
                        "cap": sp.natural_frequency**2 / n_alpha,
                    },
                    sp,
                )
        else:
            add(
                "short_period_damping",
                spec["short_period_damping"]["paragraph"],
                None,
                {"note": "short period not oscillatory (real roots); Table IV does not apply"},
                sp,
            )
    if "phugoid" in names:
        ph = analysis.get("phugoid")
        zeta = ph.damping_ratio if ph.damping_ratio is not None else 1.0
        add(
            "phugoid_damping",
            spec["phugoid"]["paragraph"],
            phugoid_level(zeta, ph.time_to_double_s),
            {"damping_ratio": zeta, "time_to_double_s": ph.time_to_double_s},
            ph,
        )
    if "dutch_roll" in names:
        dr = analysis.get("dutch_roll")
        add(
            "dutch_roll",
            spec["dutch_roll"]["paragraph"],
            dutch_roll_level(dr.damping_ratio, dr.natural_frequency, cat, cls),
            {
                "damping_ratio": dr.damping_ratio,
                "natural_frequency": dr.natural_frequency,
                "damping_times_frequency": dr.damping_ratio * dr.natural_frequency,
            },
            dr,
        )
    if "roll" in names:
        ro = analysis.get("roll")
        tau = ro.time_constant_s if ro.stable else float("inf")
        add(
            "roll_time_constant",
            spec["roll"]["paragraph"],
            roll_level(tau, cat, cls),
            {"time_constant_s": ro.time_constant_s, "stable": ro.stable},
            ro,
        )
    if "spiral" in names:
        s = analysis.get("spiral")
        add(
            "spiral",
            spec["spiral"]["paragraph"],
            spiral_level(s.eigenvalue.real, cat),
            {"eigenvalue": s.eigenvalue.real, "time_to_double_s": s.time_to_double_s},
            s,
        )
    # a divergence no criterion above judges (an unstable mode the classification calls "other",
    # as the real root of a statically unstable airframe): held to the phugoid's Level 3 limit on
    # its time to double, the only bound the specification puts on a slow divergence
    limit = spec["phugoid"]["levels"]["3"]["min_time_to_double_s"]
    for m in analysis:
        if m.name in JUDGED_MODES or m.time_to_double_s is None:
            continue
        add(
            f"divergence ({m.name})",
            f"{spec['phugoid']['paragraph']}: Level 3 needs a time to double of {limit:g} s or more",
            3 if m.time_to_double_s >= limit else 4,
            {"eigenvalue": [m.eigenvalue.real, m.eigenvalue.imag], "time_to_double_s": m.time_to_double_s,
             "mode": m.name, "note": m.note},
            m,
        )  # fmt: skip
    return HandlingQualities(cls, cat, rows)
