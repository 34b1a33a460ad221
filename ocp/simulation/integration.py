"""Simulation: integrate a model's ``f(x, u, p)`` from a named initial state.

CVODES (variable step, BDF, exact Jacobians from CasADi) by default, a fixed-step classical RK4 for
comparison and for matching generated C. Controls are constant, or functions of time held constant
over each output step ``dt`` (zero-order hold, as a sampled control system applies them).
"""

from __future__ import annotations

import csv
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field
from pathlib import Path

import casadi as ca
import numpy as np

from ocp.core import interrupts
from ocp.core.errors import InputError, SolveError
from ocp.core.files import atomic_path
from ocp.core.limits import check_time_grid
from ocp.core.model import Model
from ocp.core.registry import as_model
from ocp.core.variables import check_within_limits
from ocp.physics.atmosphere import check_altitude
from ocp.simulation.rk4 import rk4_step_function

METHODS = ("cvodes", "rk4")
BACKENDS = ("casadi", "compiled")


@dataclass
class SimulationResult:
    """Named time series of a simulation (SI units): ``time`` (s), and dicts of arrays by name."""

    model: str
    time: np.ndarray
    states: dict[str, np.ndarray]
    controls: dict[str, np.ndarray]
    outputs: dict[str, np.ndarray]
    parameters: dict[str, float]
    units: dict[str, str]
    method: str
    wall_time_s: float
    info: dict = field(default_factory=dict)

    def __repr__(self) -> str:
        t = self.time
        span = f"{t[0]:g} to {t[-1]:g} s" if len(t) else "no samples"
        return f"<SimulationResult {self.model}: {span}, {len(t)} samples, {self.method}>"

    def final_state(self) -> dict[str, float]:
        return {k: float(v[-1]) for k, v in self.states.items()}

    def at(self, t: float) -> dict[str, float]:
        """States, controls and outputs linearly interpolated at time ``t`` (s)."""
        out = {}
        for series in (self.states, self.controls, self.outputs):
            for k, v in series.items():
                out[k] = float(np.interp(t, self.time, v))
        return out

    def to_dict(self) -> dict:
        return {
            "model": self.model,
            "method": self.method,
            "wall_time_s": self.wall_time_s,
            "time": self.time.tolist(),
            "states": {k: v.tolist() for k, v in self.states.items()},
            "controls": {k: v.tolist() for k, v in self.controls.items()},
            "outputs": {k: v.tolist() for k, v in self.outputs.items()},
            "parameters": self.parameters,
            "units": self.units,
        }

    def report(self, units: str | None = None) -> str:
        """A table for people: each state at the start and the end, in the display units ``units``
        (``si``, ``imperial``, ``aviation``; default the current system)."""
        from ocp.core.display import check_system, to_display

        system = check_system(units)
        duration = float(self.time[-1] - self.time[0]) if self.time.size else 0.0
        lines = [
            f"{self.model}: simulated {duration:g} s with {self.method} in {self.wall_time_s * 1e3:.1f} ms",
            f"{'state':<12} {'initial':>14} {'final':>14}  unit",
        ]
        for name, series in self.states.items():
            ends, unit = to_display(np.array([series[0], series[-1]]), self.units.get(name, ""), name, system)
            lines.append(f"{name:<12} {ends[0]:>14.6g} {ends[1]:>14.6g}  {unit}")
        return "\n".join(lines)

    __str__ = report

    def columns(self) -> dict[str, np.ndarray]:
        cols = {"time": self.time}
        cols.update(self.states)
        cols.update(self.controls)
        cols.update(self.outputs)
        return cols

    def to_csv(self, path: str | Path) -> Path:
        """Write one row per time point; the header row names each column with its unit."""
        path = Path(path)
        cols = self.columns()
        units = {"time": "s", **self.units}
        with atomic_path(path, "CSV file") as temporary, temporary.open("w", newline="") as fh:
            writer = csv.writer(fh)
            writer.writerow([f"{k} [{units.get(k, '-')}]" for k in cols])
            for row in zip(*cols.values(), strict=True):
                writer.writerow([repr(float(v)) for v in row])
        return path

    def plot(
        self,
        path: str | Path,
        names: list[str] | None = None,
        *,
        min_span: dict | None = None,
        title: str | None = None,
    ) -> Path:
        """Plot states (or the given names) against time into an image file; ``min_span`` ({name:
        SI value}) keeps a panel at least that tall, ``title`` heads the figure (see
        :func:`ocp.core.figures.plot_time_series`)."""
        from ocp.core.figures import plot_time_series

        return plot_time_series(self, path, names, min_span=min_span, title=title)


def _control_schedule(
    model: Model, controls, times: np.ndarray
) -> tuple[np.ndarray, Callable[[float], np.ndarray] | None]:
    """Controls on each interval [t_k, t_k+1): a (nu, N) array, sampled at interval starts."""
    nu = len(model.controls)
    if callable(controls):
        samples = []
        for t in times:
            value = controls(float(t))
            if not isinstance(value, Mapping):
                raise InputError(
                    f"controls: the function of time returned {type(value).__name__}; expected a dict "
                    f"of control name to value ({', '.join(model.control_names)})"
                )
            samples.append(model.control_array(dict(value)))
        return np.array(samples).T.reshape(nu, -1), controls
    if controls is not None and not isinstance(controls, Mapping):  # a vector in schema order
        base = model.control_array(controls)
        return np.repeat(base.reshape(nu, 1), len(times), axis=1), None
    controls = dict(controls or {})
    model.check_control_names(controls)
    constant = {k: v for k, v in controls.items() if not callable(v)}
    varying = {k: v for k, v in controls.items() if callable(v)}
    base = model.control_array(constant)
    arr = np.repeat(base.reshape(nu, 1), len(times), axis=1)
    for name, fn in varying.items():
        i = model.controls.index(name)
        arr[i, :] = [float(fn(float(t))) for t in times]
        if not np.all(np.isfinite(arr[i, :])):
            raise InputError(f"control '{name}': the schedule returned a non-finite value")
    return arr, None


def simulate(
    model: Model,
    duration: float,
    state: Mapping[str, float] | None = None,
    controls: Mapping | Callable | None = None,
    parameters: Mapping[str, float] | None = None,
    *,
    method: str = "cvodes",
    dt: float = 0.01,
    rtol: float = 1e-9,
    atol: float = 1e-9,
    backend: str = "casadi",
    compiled=None,
) -> SimulationResult:
    """Integrate ``model`` for ``duration`` seconds; returns named time series.

    Parameters
    ----------
    model : Model or str
        a model or a registered name
    duration : float, s
    state : dict of name to value (SI), optional
        the initial state; missing names take their defaults
    controls : dict or callable, optional
        by name, each a number or a function of time (s); or one function ``t -> {name: value}``;
        held constant over each step ``dt``
    parameters : dict of name to value (SI), optional
        overrides of the model's parameter values
    method : {"cvodes", "rk4"}
        CVODES (variable step, restarted where a control jumps) or fixed-step RK4
    dt : float, s, default 0.01
        the output spacing and the control hold (and the RK4 step)
    rtol, atol : float, default 1e-9
        CVODES tolerances
    backend : {"casadi", "compiled"}
        evaluate the dynamics with CasADi or from a generated C library
    compiled : CompiledModel or path, optional
        the library for ``backend="compiled"`` (:func:`ocp.load_compiled` or its path)
    """
    model = as_model(model)
    if method not in METHODS:
        raise InputError(f"unknown simulation method '{method}'; allowed: {', '.join(METHODS)}")
    if backend not in BACKENDS:
        raise InputError(f"unknown backend '{backend}'; allowed: {', '.join(BACKENDS)}")
    steps = check_time_grid(duration, dt)
    duration = float(duration)  # a NumPy float32 or a 0-d array gives a float64 time grid
    dt = duration / steps
    times = np.linspace(0.0, duration, steps + 1)

    x0 = model.state_array({} if state is None else state)
    check_within_limits(model.states, x0[:, None], "initial state", "simulate")
    check_initial_altitude(model, x0)
    p = model.parameter_array(parameters)
    hit = model.singularity(x0.reshape(-1, 1))
    if hit is not None:
        raise InputError(f"simulation cannot start: {hit[1]}")
    dynamics = _dynamics_for(model, backend, compiled)
    u_grid, _ = _control_schedule(model, controls, times[:-1])
    check_within_limits(model.controls, u_grid, "control", "simulate")
    with np.errstate(all="ignore"):
        rates = np.asarray(model.dynamics(x0, u_grid[:, 0], p), dtype=float).reshape(-1)
    if not np.all(np.isfinite(rates)):
        name = model.state_names[int(np.flatnonzero(~np.isfinite(rates))[0])]
        raise InputError(
            f"simulate: the equations of {model.label} are not finite at the initial state and controls "
            f"({name}_dot = {rates[model.state_names.index(name)]:g}); they lie where the model's data "
            "do not reach (see its envelope: ocp models " + model.label + ")"
        )

    start = time.perf_counter()
    if method == "cvodes":
        x_traj = _integrate_cvodes(model, dynamics, x0, u_grid, p, times, rtol, atol)
    else:
        x_traj = _integrate_rk4(dynamics, x0, u_grid, p, dt)
    wall = time.perf_counter() - start

    x_all = np.hstack([x0.reshape(-1, 1), x_traj])
    finite = np.all(np.isfinite(x_all), axis=0)
    last = int(np.argmin(finite)) if not finite.all() else len(times)
    hit = model.singularity(x_all[:, :last])
    if hit is not None:
        raise SolveError(f"simulation stopped at t = {times[hit[0]]:.4g} s: {hit[1]}")
    if not np.all(np.isfinite(x_all)):
        bad = np.where(~np.all(np.isfinite(x_all), axis=0))[0][0]
        raise SolveError(f"simulation diverged: non-finite state at t = {times[bad]:.4g} s")
    u_all = np.hstack([u_grid, u_grid[:, -1:]])
    y_all = np.asarray(model.output_function.map(len(times))(x_all, u_all, p))
    units = model.units
    return SimulationResult(
        model=model.label,
        time=times,
        states={n: x_all[i] for i, n in enumerate(model.state_names)},
        controls={n: u_all[i] for i, n in enumerate(model.control_names)},
        outputs={n: y_all[i] for i, n in enumerate(model.output_names)},
        parameters=model.parameters.to_dict(p),
        units=units,
        method=method,
        wall_time_s=wall,
        info={"dt": dt, "backend": backend},
    )


def check_initial_altitude(model: Model, x0: np.ndarray) -> None:
    """An altitude state ``h`` (m) starts inside the atmosphere model's range."""
    if "h" in model.states and model.states["h"].unit == "m":
        check_altitude(float(x0[model.states.index("h")]), "initial altitude h")


def _dynamics_for(model: Model, backend: str, compiled) -> ca.Function:
    if backend == "casadi":
        return model.dynamics
    if compiled is None:
        raise InputError("backend='compiled' needs compiled= (ocp.load_compiled(...) or a library path)")
    if isinstance(compiled, str | Path):
        from ocp.ccode.compiled import load_compiled

        compiled = load_compiled(compiled)
    dynamics = getattr(compiled, "dynamics", None)
    if not isinstance(dynamics, ca.Function):
        raise InputError(
            f"compiled= must be ocp.load_compiled(...) or a library path, got {type(compiled).__name__}"
        )
    sizes = tuple(dynamics.numel_in(i) for i in range(3))
    expected = (len(model.states), len(model.controls), len(model.parameters))
    names = getattr(compiled, "state_names", None)
    other = getattr(compiled, "name", "?")
    if sizes != expected or (names is not None and list(names) != model.state_names):
        raise InputError(
            f"the compiled library '{getattr(compiled, 'library', '?')}' was generated for model '{other}' "
            f"({sizes[0]} states, {sizes[1]} controls, {sizes[2]} parameters), not for '{model.name}' "
            f"({expected[0]}, {expected[1]}, {expected[2]}); generate it from this model with ocp codegen"
        )
    return dynamics


def _integrate_cvodes(model, dynamics, x0, u_grid, p, times, rtol, atol) -> np.ndarray:
    """CVODES over each stretch of constant controls; it restarts where a control jumps, since a
    step across a discontinuity would fail the error test."""
    sym = ca.MX if model.symbol_type is ca.MX or not isinstance(dynamics, ca.Function) else ca.SX
    x = sym.sym("x", len(model.states))
    u = sym.sym("u", len(model.controls))
    pp = sym.sym("p", len(model.parameters))
    dae = {"x": x, "u": u, "p": pp, "ode": dynamics(x, u, pp)}
    # SUNDIALS' own warnings would print lines on stderr: a failure is reported below instead
    opts = {"abstol": atol, "reltol": rtol, "max_num_steps": 100000, "disable_internal_warnings": True}
    dt = times[1] - times[0]
    n = u_grid.shape[1]
    jumps = np.flatnonzero(np.any(u_grid[:, 1:] != u_grid[:, :-1], axis=0)) + 1
    starts = [0, *jumps.tolist()]
    ends = [*jumps.tolist(), n]
    integrators: dict[int, ca.Function] = {}
    pieces, state = [], x0
    for a, b in zip(starts, ends, strict=True):
        length = b - a
        if length not in integrators:
            grid = dt * np.arange(1, length + 1)
            integrators[length] = ca.integrator("simulate", "cvodes", dae, 0.0, grid, opts)
        try:
            result = integrators[length](x0=state, u=np.repeat(u_grid[:, a : a + 1], length, axis=1), p=p)
        except RuntimeError as exc:
            interrupts.raise_if_interrupted()  # a Ctrl-C that CVODES turned into a failure
            raise SolveError(
                f"CVODES failed between t = {times[a]:.4g} s and {times[b]:.4g} s: {str(exc).splitlines()[-1]}"
            ) from None
        piece = np.asarray(result["xf"]).reshape(len(x0), length)
        pieces.append(piece)
        state = piece[:, -1]
    return np.hstack(pieces)


def _integrate_rk4(dynamics, x0, u_grid, p, dt) -> np.ndarray:
    nx, nu, np_ = x0.size, u_grid.shape[0], p.size
    sym = ca.SX if dynamics.is_a("SXFunction") else ca.MX
    step = rk4_step_function(dynamics, nx, nu, np_, sym)
    n = u_grid.shape[1]
    x = ca.MX.sym("x", nx)
    u = ca.MX.sym("u", nu)
    pp = ca.MX.sym("p", np_)
    stepper = ca.Function("rk4_fixed", [x, u, pp], [step(x, u, pp, dt)])
    trajectory = stepper.mapaccum("rk4_trajectory", n)
    return np.asarray(trajectory(x0, u_grid, np.repeat(p.reshape(-1, 1), n, axis=1)))
