"""Test inputs for simulations: steps, pulses, doublets, ramps and frequency sweeps, as functions of
time (s) to add to a control's trim value.

Each function returns an :class:`Input`: ``input(t)`` is the increment at time ``t`` (in the
control's SI unit), and ``input.on(base)`` the control history ``t -> base + input(t)`` that
``ocp.simulate`` takes for a control::

    trim = ocp.trim(beaver, 45.0)
    elevator = ocp.inputs.doublet(math.radians(2), start=1.0, width=1.0).on(trim.controls["elevator"])
    ocp.simulate(beaver, 10, trim.state, {**trim.controls, "elevator": elevator})

On the command line: ``ocp simulate MODEL --from-trim --input elevator=doublet:2deg:1s:1s``
(:func:`parse_input`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from ocp.core.errors import InputError
from ocp.core.units import parse_quantity


@dataclass(frozen=True)
class Input:
    """An input signal: ``kind``, its parameters (SI) and the function of time it is."""

    kind: str
    parameters: dict
    function: Callable[[float], float]

    def __call__(self, t: float) -> float:
        return float(self.function(float(t)))

    def on(self, base: float) -> Callable[[float], float]:
        """The control history ``t -> base + self(t)``."""
        return lambda t: float(base) + self(t)

    def describe(self) -> str:
        return f"{self.kind}(" + ", ".join(f"{k}={v:g}" for k, v in self.parameters.items()) + ")"


def _time(value: float, name: str) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value) and value >= 0):
        raise InputError(f"input {name} must be a time of 0 s or more, got {value!r}")
    return float(value)


def _amount(value: float, name: str) -> float:
    if not (isinstance(value, int | float) and math.isfinite(value)):
        raise InputError(f"input {name} must be a finite number, got {value!r}")
    return float(value)


def step(amplitude: float, start: float = 0.0) -> Input:
    """``amplitude`` from ``start`` (s) on."""
    a, t0 = _amount(amplitude, "amplitude"), _time(start, "start")
    return Input("step", {"amplitude": a, "start": t0}, lambda t: a if t >= t0 else 0.0)


def pulse(amplitude: float, start: float, width: float) -> Input:
    """``amplitude`` during [start, start + width) (s)."""
    a, t0, w = _amount(amplitude, "amplitude"), _time(start, "start"), _time(width, "width")
    return Input("pulse", {"amplitude": a, "start": t0, "width": w}, lambda t: a if t0 <= t < t0 + w else 0.0)


def doublet(amplitude: float, start: float, width: float) -> Input:
    """``+amplitude`` during [start, start + width), ``-amplitude`` during the next ``width`` (s)."""
    a, t0, w = _amount(amplitude, "amplitude"), _time(start, "start"), _time(width, "width")

    def value(t: float) -> float:
        if t0 <= t < t0 + w:
            return a
        if t0 + w <= t < t0 + 2 * w:
            return -a
        return 0.0

    return Input("doublet", {"amplitude": a, "start": t0, "width": w}, value)


def ramp(rate: float, start: float = 0.0, stop: float = math.inf) -> Input:
    """Growing at ``rate`` (unit/s) from ``start`` to ``stop`` (s), held after."""
    r, t0 = _amount(rate, "rate"), _time(start, "start")
    t1 = float(stop) if stop == math.inf else _time(stop, "stop")
    if t1 < t0:
        raise InputError(f"input ramp: stop {t1:g} s is before start {t0:g} s")
    return Input(
        "ramp", {"rate": r, "start": t0, "stop": t1}, lambda t: r * (min(t, t1) - t0) if t >= t0 else 0.0
    )


def frequency_sweep(amplitude: float, f0: float, f1: float, start: float, duration: float) -> Input:
    """A linear chirp ``amplitude sin(2 pi (f0 tau + (f1 - f0) tau^2 / (2 duration)))`` for
    ``tau = t - start`` in [0, duration) (frequencies in Hz, times in s), zero outside."""
    a = _amount(amplitude, "amplitude")
    lo, hi = _amount(f0, "f0"), _amount(f1, "f1")
    if lo <= 0 or hi <= 0:
        raise InputError(f"input sweep: frequencies must be positive (Hz), got {lo:g} and {hi:g}")
    t0, T = _time(start, "start"), _time(duration, "duration")
    if T <= 0:
        raise InputError("input sweep: duration must be positive (s)")

    def value(t: float) -> float:
        tau = t - t0
        if not 0.0 <= tau < T:
            return 0.0
        return a * math.sin(2 * math.pi * (lo * tau + (hi - lo) * tau * tau / (2 * T)))

    return Input("sweep", {"amplitude": a, "f0": lo, "f1": hi, "start": t0, "duration": T}, value)


# kind -> (function, argument names, unit of each: "" the control's, "s" seconds, "Hz")
KINDS = {
    "step": (step, ("amplitude", "start"), ("", "s")),
    "pulse": (pulse, ("amplitude", "start", "width"), ("", "s", "s")),
    "doublet": (doublet, ("amplitude", "start", "width"), ("", "s", "s")),
    "ramp": (ramp, ("rate", "start", "stop"), ("/s", "s", "s")),
    "sweep": (frequency_sweep, ("amplitude", "f0", "f1", "start", "duration"), ("", "Hz", "Hz", "s", "s")),
}


def parse_input(text: str, unit: str, what: str = "--input") -> Input:
    """``kind:arg:arg...`` (e.g. ``doublet:2deg:1s:1s``, ``step:0.1:5s``, ``ramp:1deg/s:2s:4s``,
    ``sweep:1deg:0.1:2:1s:20s``); amplitudes in the control's ``unit`` or with a unit, times in s."""
    kind, *args = (part.strip() for part in str(text).split(":"))
    if kind not in KINDS:
        raise InputError(f"{what}: unknown input '{kind}' in '{text}'; allowed: {', '.join(KINDS)}")
    function, names, units = KINDS[kind]
    required = 1 if kind in ("step", "ramp") else len(names)
    if not required <= len(args) <= len(names):
        usage = ":".join([kind, *names])
        raise InputError(f"{what}: '{text}' needs {usage} ({required} to {len(names)} values after '{kind}')")
    values = []
    for arg, name, kind_unit in zip(args, names, units, strict=False):
        target = unit + kind_unit if kind_unit in ("", "/s") else kind_unit
        if kind_unit == "Hz":
            values.append(parse_quantity(arg.removesuffix("Hz"), None, what=f"{what} {name}"))
        else:
            values.append(
                parse_quantity(arg, target if target not in ("-", "-/s") else None, what=f"{what} {name}")
            )
    return function(*values)


def from_csv(path, controls) -> dict[str, Callable[[float], float]]:
    """Control histories from a CSV file: a ``time`` column (s) and one column per control, named
    as the control, optionally with a unit (``elevator [deg]``); each value is held from its time
    to the next row's (before the first row: the first value, after the last: the last).
    ``controls`` is the model's control schema. Returns ``{name: t -> value}`` (SI)."""
    import bisect
    import csv
    from pathlib import Path

    from ocp.core.errors import shorten

    path = Path(path)
    shown = shorten(str(path))
    try:
        with open(path, newline="", encoding="utf-8") as fh:
            rows = list(csv.reader(fh))
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(
            f"control CSV '{shown}' cannot be read: {getattr(exc, 'strerror', None) or exc}"
        ) from None
    rows = [r for r in rows if any(cell.strip() for cell in r)]
    if len(rows) < 2:
        raise InputError(f"control CSV '{shown}' needs a header (time, control names) and at least one row")
    header = [cell.strip() for cell in rows[0]]
    columns = []
    for cell in header:
        name, _, unit = cell.partition("[")
        columns.append((name.strip(), unit.rstrip("]").strip() or None))
    if columns[0][0] != "time":
        raise InputError(f"control CSV '{shown}': the first column must be 'time' (s), got '{header[0]}'")
    for name, _ in columns[1:]:
        controls[name]  # an unknown name is an error naming the controls
    times, values = [], [[] for _ in columns[1:]]
    for k, row in enumerate(rows[1:], start=2):
        if len(row) != len(columns):
            raise InputError(f"control CSV '{shown}' line {k}: {len(row)} values for {len(columns)} columns")
        for name, cell in zip(["time", *(n for n, _ in columns[1:])], row, strict=False):
            if _not_finite(cell.strip()):  # before the header's unit is appended to it ('nandeg')
                raise InputError(
                    f"control CSV '{shown}' line {k} {name}: '{cell.strip()}' is not a finite number"
                )
        t = parse_quantity(row[0].strip() + (columns[0][1] or ""), "s", what=f"control CSV line {k} time")
        if times and t <= times[-1]:
            raise InputError(
                f"control CSV '{shown}' line {k}: times must increase, got {t:g} s after {times[-1]:g} s"
            )
        times.append(t)
        for j, (name, unit) in enumerate(columns[1:]):
            text = row[j + 1].strip() + (unit or "")
            values[j].append(parse_quantity(text, controls[name].unit, what=f"control CSV line {k} {name}"))

    def held(series):
        return lambda t: series[max(0, bisect.bisect_right(times, float(t)) - 1)]

    return {name: held(series) for (name, _), series in zip(columns[1:], values, strict=True)}


def _not_finite(text: str) -> bool:
    """``text`` is a number that is not finite (nan, inf); other texts are parsed with their units."""
    try:
        return not math.isfinite(float(text))
    except ValueError:
        return False
