"""OMPL's RRTConnect with our exact arm collision checker: the classical baseline of the 6D
regime and the source of its collision-free training paths.

The state space is R⁶ with bounds [−π, π]⁶.  States are checked by ``ArmCollision``; motions
by a motion validator that checks the straight segment at joint steps ≤ 0.01 rad in one
batched call, the same resolution as the dense pass/fail check, so an OMPL path passes the
dense check by construction.  After a solution, OMPL's path simplifier (shortcutting and
smoothing with the same validator) runs for at most ``simplify_seconds``, or for a number of
collision checks (``simplify_checks``), which makes the path independent of the machine's load.

OMPL is an optional dependency (``pip install ompl``); without it these functions raise a
one-line ``OMPLMissing`` (a ValueError).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np

from robotics.manipulator6d.collision import DENSE_STEP, ArmCollision


class OMPLMissing(ValueError):
    pass


def _ompl():
    try:
        import ompl.base as ob
        import ompl.geometric as og
        import ompl.util as ou
    except ImportError:
        raise OMPLMissing("OMPL is not installed here (pip install ompl)") from None
    ou.setLogLevel(ou.LogLevel.LOG_NONE)
    return ob, og


@dataclass
class PlanResult:
    path: np.ndarray | None  # (K+1, 6) from start to goal, None when unsolved
    seconds: float  # wall time of solve + simplification
    solve_seconds: float
    status: str

    @property
    def solved(self) -> bool:
        return self.path is not None


class RRTConnectPlanner:
    """One OMPL setup per scene; ``plan`` may be called for many queries."""

    def __init__(self, checker: ArmCollision, max_step: float = DENSE_STEP, seed: int | None = None):
        ob, og = _ompl()
        self.checker, self.max_step = checker, float(max_step)
        lo, hi = checker.arm.limits
        n = checker.arm.dof
        space = ob.RealVectorStateSpace(n)
        bounds = ob.RealVectorBounds(n)
        bounds.setLow(lo)
        bounds.setHigh(hi)
        space.setBounds(bounds)
        self.n, self.space = n, space
        self.setup = og.SimpleSetup(space)
        si = self.setup.getSpaceInformation()
        self.setup.setStateValidityChecker(self._state_valid)
        step = self.max_step

        count = self._count = [0]  # a list, not self: the validator must not hold the planner (cycle)

        class DenseMotionValidator(ob.MotionValidator):
            def checkMotion(mv, s1, s2):  # noqa: N805 (OMPL's callback)
                a, b = np.array(s1[0:n]), np.array(s2[0:n])
                m = max(1, math.ceil(float(np.abs(b - a).max()) / step))
                t = np.arange(1, m + 1, dtype=np.float64)[:, None] / m
                count[0] += m
                return not bool(checker.collides_numpy(a + t * (b - a)).any())

        self._mv = DenseMotionValidator(si)
        si.setMotionValidator(self._mv)
        self.setup.setPlanner(og.RRTConnect(si))
        if seed is not None:
            import ompl.util as ou

            ou.RNG.setSeed(int(seed))
        self._ob = ob

    @property
    def checks(self) -> int:
        """Configurations collision-checked so far (states and motion samples)."""
        return self._count[0]

    def _state_valid(self, s) -> bool:
        self._count[0] += 1
        return not bool(self.checker.collides_numpy(np.array(s[0:self.n])))

    def _state(self, q: np.ndarray):
        s = self.space.allocState()
        for i in range(self.n):
            s[i] = float(q[i])
        return s

    def _work_limit(self, checks: int, seconds: float):
        """Stop after ``checks`` more collision-checked configurations (or, against a runaway,
        ``seconds`` of wall time)."""
        c0, deadline = self.checks, time.perf_counter() + float(seconds)
        return self._ob.PlannerTerminationCondition(lambda: self.checks - c0 >= checks or time.perf_counter() > deadline)

    def plan(self, start: np.ndarray, goal: np.ndarray, time_limit: float = 10.0,
             simplify_seconds: float = 1.0, max_checks: int | None = None,
             simplify_checks: int | None = None) -> PlanResult:
        """RRTConnect from start to goal (each (6,)) within time_limit seconds, then simplify for
        simplify_seconds.  With ``max_checks`` (``simplify_checks``) the search (the simplification)
        instead stops after that many collision-checked configurations: a budget of work, not of
        time, so the outcome is the same on a fast or a loaded machine, given the seed; the
        seconds then only cap a runaway."""
        self.setup.clear()
        self.setup.setStartAndGoalStates(self._state(start), self._state(goal))
        t0 = time.perf_counter()
        if max_checks is None:
            status = self.setup.solve(float(time_limit))
        else:
            status = self.setup.solve(self._work_limit(max_checks, time_limit))
        t_solve = time.perf_counter() - t0
        text = str(status)
        if not self.setup.haveExactSolutionPath():
            return PlanResult(None, t_solve, t_solve, text)
        if simplify_checks is not None:
            if simplify_checks > 0:
                self.setup.simplifySolution(self._work_limit(simplify_checks, simplify_seconds))
        elif simplify_seconds > 0:
            self.setup.simplifySolution(float(simplify_seconds))
        p = self.setup.getSolutionPath()
        path = np.array([p.getState(k)[0:self.n] for k in range(p.getStateCount())], dtype=np.float64)
        return PlanResult(path, time.perf_counter() - t0, t_solve, text)
