"""Continuation (ocp.maneuvers.continuation): a maneuver the direct solve does not get through is
solved from an easier problem's answer; the easier problems' changes never outlive them."""

from __future__ import annotations

from types import SimpleNamespace

import pytest
from test_maneuver import DoubleIntegrator

from ocp.core.errors import InputError
from ocp.maneuvers.continuation import RELAXATION, coarse_meshes, solve_with_continuation
from ocp.maneuvers.problem import Maneuver


def _rest_to_rest(intervals: int = 30) -> Maneuver:
    m = Maneuver(DoubleIntegrator())
    ph = m.add_phase("move", duration=(0.5, 10.0), intervals=intervals)
    ph.initial(x=0.0, v=0.0).final(x=1.0, v=0.0).bounds(speed=(-0.8, 0.8))
    m.minimize_time()
    return m


def test_continuation_gets_through_where_the_direct_solve_stops():
    """With at most 12 IPOPT iterations the 30-interval problem (13 from the automatic guess) does
    not solve directly; its coarse mesh does, and the real problem then solves from that answer,
    to the optimum of an unlimited direct solve."""
    reference = _rest_to_rest().solve(continuation=False)
    direct = _rest_to_rest().solve(max_iterations=12, continuation=False, on_failure="return")
    assert not direct.success and direct.status == "Maximum_Iterations_Exceeded"
    events = []
    solved = _rest_to_rest().solve(max_iterations=12, callback=events.append)
    assert solved.success and solved.continuation == "a coarse mesh"
    assert solved.objective == pytest.approx(reference.objective, rel=1e-6)
    solves = [e for e in events if e["event"] == "solve"]
    assert [e["success"] for e in solves] == [False, True, True]
    assert solved.to_dict()["continuation"] == "a coarse mesh"
    assert "continuation: solved from the answer on a coarse mesh" in solved.report()


class _Stub:
    """A solve function: fails without a guess on the fine mesh; the coarse problem fails unless
    its final conditions are relaxed (when ``needs_relaxing``)."""

    def __init__(self, maneuver, fine: int, needs_relaxing: bool, real_fails: bool = False):
        self.maneuver, self.fine, self.needs_relaxing, self.real_fails = (
            maneuver,
            fine,
            needs_relaxing,
            real_fails,
        )
        self.calls = []

    def __call__(self, meshes, guess):
        intervals = len(meshes["move"].fractions)
        finals = dict(self.maneuver.phases[0].final_conditions)
        self.calls.append((intervals, guess is not None, finals))
        relaxed = finals["x"][0] < finals["x"][1]
        if intervals == self.fine:
            ok = guess is not None and not self.real_fails
        else:
            ok = relaxed or not self.needs_relaxing
        return SimpleNamespace(success=ok, status="Solve_Succeeded" if ok else "Infeasible_Problem_Detected")


@pytest.mark.parametrize("needs_relaxing", [False, True])
def test_easier_problems_in_order_and_conditions_restored(needs_relaxing):
    m = _rest_to_rest()
    meshes = {"move": m.phases[0].mesh}
    stub = _Stub(m, 30, needs_relaxing)
    notes = []
    solution = solve_with_continuation(m, stub, meshes, notes.append)
    assert solution.success
    expected = "a coarse mesh with relaxed final conditions" if needs_relaxing else "a coarse mesh"
    assert solution.continuation == expected
    assert [c[:2] for c in stub.calls][:2] == [(30, False), (10, False)]
    relaxed_call = stub.calls[-2][2]
    if needs_relaxing:
        lo, hi = relaxed_call["x"]
        assert (lo, hi) == pytest.approx((1.0 - RELAXATION, 1.0 + RELAXATION))  # the scale of x is 1
    assert m.phases[0].final_conditions["x"] == (1.0, 1.0)  # restored
    assert notes and "solving on a coarse mesh first" in notes[0]


def test_when_nothing_gets_through_the_direct_answer_stays():
    m = _rest_to_rest()
    stub = _Stub(m, 30, needs_relaxing=False, real_fails=True)
    solution = solve_with_continuation(m, stub, {"move": m.phases[0].mesh})
    assert not solution.success and solution.continuation is None and stub.calls[0][:2] == (30, False)
    assert m.phases[0].final_conditions["x"] == (1.0, 1.0)


def test_coarse_meshes_and_the_option():
    m = _rest_to_rest(intervals=3)
    assert coarse_meshes({"move": m.phases[0].mesh}) is None  # at least 3: nothing coarser
    assert len(coarse_meshes({"move": _rest_to_rest(30).phases[0].mesh})["move"].fractions) == 10
    with pytest.raises(InputError, match="continuation"):
        _rest_to_rest().solve(continuation="yes")
