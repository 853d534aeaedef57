# SPDX-License-Identifier: MIT
"""A Gymnasium-style environment around the product's safety filter, in pure Python.

Debian 12 ships no python3-gymnasium, so ``SafetyFilterEnv`` does not derive from
``gymnasium.Env``: it is duck-typed to the same API (``reset(seed=None, options=None) ->
(observation, info)``, ``step(action) -> (observation, reward, terminated, truncated, info)``,
``observation_space`` and ``action_space`` with ``shape``, ``dtype``, ``low``, ``high``,
``sample()`` and ``contains()``), so code written against Gymnasium runs on it unchanged.

Each step, the agent's action chooses where the nominal controller steers; the product's
``SafetyFilter`` (earshot.SafetyFilter, the C++ filter) turns that into a command that keeps every
barrier condition, and the simulator's exact unicycle flow (earshot.sim.unicycle_flow) moves the
robot for one control period.
"""
import math

import numbers

import numpy as np

from ._earshot import FilterParams, SafetyFilter
from . import sim as _sim

__all__ = ["SafetyFilterEnv", "Box"]


class Box:
    """A box of float arrays, like gymnasium.spaces.Box (low, high, shape, dtype, sample, contains)."""

    def __init__(self, low, high, dtype=np.float64):
        self.low = np.asarray(low, dtype=dtype)
        self.high = np.asarray(high, dtype=dtype)
        if self.low.shape != self.high.shape:
            raise ValueError("Box: low and high must have the same shape")
        self.shape = self.low.shape
        self.dtype = np.dtype(dtype)
        self._rng = np.random.default_rng()

    def seed(self, seed=None):
        self._rng = np.random.default_rng(seed)
        return [seed]

    def sample(self):
        low = np.where(np.isfinite(self.low), self.low, -1.0)
        high = np.where(np.isfinite(self.high), self.high, 1.0)
        return self._rng.uniform(low, high).astype(self.dtype)

    def contains(self, x):
        x = np.asarray(x)
        return x.shape == self.shape and bool(np.all(x >= self.low) and np.all(x <= self.high))

    def __repr__(self):
        return "Box(%s, %s, %s, %s)" % (self.low.min(), self.high.max(), self.shape, self.dtype)


def _default_layout():
    # The paper's scenario 1 floor: two obstacles on the way to one goal.
    return {
        "arena": (10.0, 5.5),
        "obstacles": [(4.0, 2.75, 0.5, 0.2), (7.0, 2.2, 0.4, 0.2)],
        "walls": [],
        "start": (1.0, 2.75, 0.0, 0.0),
        "goal": (9.0, 2.75),
    }


class SafetyFilterEnv:
    """A unicycle robot, static obstacles and walls, one goal, the product's safety filter in the loop.

    Observation (float64, shape (7 + 3 n,)): x, y, v, theta, goal - position (2), the risk z, then
    per obstacle its centre relative to the robot (2) and its enforced radius r + d_base z.
    Action (float64, shape (2,), in [-1, 1]^2): the steering target relative to the robot, in
    units of ``lookahead_m`` (the nominal law steers there; the filter keeps the robot safe).
    Reward: the decrease of the distance to the goal, -0.01 per step, +10 on reaching the goal
    and -10 on entering a physical radius (the filter should never let it happen).
    Terminated: goal reached (within ``reach_m``) or a physical radius entered. Truncated: after
    ``max_steps`` steps. info: the command ``u``, the nominal ``u_nom``, the filter's ``status``
    and ``relaxation``, the barriers' ``h1``, ``min_distance_m`` (to the physical radii),
    ``distance_to_goal_m``, ``steps`` and the full ``filter_info`` (earshot.StepInfo).

    Arguments:
      layout       dict with obstacles [(x, y, r, d_base)], walls [(ax, ay, bx, by[, clearance])],
                   start (x, y, v, theta), goal (x, y); or a scenario (file path or dict,
                   docs/scenarios.md): its obstacles, walls, start and last waypoint. Default:
                   two obstacles between a start and a goal.
      params       earshot.FilterParams or dict (default: elliptical with relax on)
      risk         the risk z: a number in [0, 1], or a function of the time in seconds
      perturbation on reset, obstacle centres move by U(-f r, f r) per axis (f = perturbation)
      max_steps, lookahead_m, reach_m, period_us: as named
    """

    metadata = {"render_modes": []}
    render_mode = None

    def __init__(self, layout=None, params=None, risk=0.0, perturbation=0.0, max_steps=600, lookahead_m=1.0,
                 reach_m=0.25, period_us=100000):
        if layout is None:
            layout = _default_layout()
        elif not (isinstance(layout, dict) and "goal" in layout):
            s = _sim.load_scenario(layout)
            clearance = s["controller"]["wall_clearance_m"]
            layout = {"arena": s["arena"], "obstacles": s["obstacles"],
                      "walls": [tuple(w) + (clearance,) for w in s["walls"]],
                      "start": s["start"], "goal": s["waypoints"][-1]}
        if "start" not in layout:
            raise ValueError("layout needs 'start' [x, y, v, theta] and 'goal' [x, y]")
        try:
            obstacles = np.array(layout.get("obstacles", []), dtype=np.float64)
            if obstacles.size == 0:
                obstacles = np.zeros((0, 4))
            obstacles = obstacles.reshape(-1, obstacles.shape[-1]) if obstacles.ndim >= 1 else obstacles
            if obstacles.ndim != 2 or obstacles.shape[1] not in (3, 4):
                raise ValueError("layout obstacles must be rows [x, y, radius] or [x, y, radius, d_base]")
            if obstacles.shape[1] == 3:
                obstacles = np.hstack([obstacles, np.zeros((len(obstacles), 1))])
            self._obstacles = obstacles
            walls = layout.get("walls", [])
            self._walls = np.array(walls, dtype=np.float64).reshape(len(walls), -1) if len(walls) else None
            self._start = np.array(layout["start"], dtype=np.float64).reshape(4)
            self._goal = np.array(layout["goal"], dtype=np.float64).reshape(2)
        except (TypeError, ValueError) as e:
            raise ValueError("layout: %s" % str(e).splitlines()[0]) from None
        if params is None:
            params = FilterParams(mode="elliptical", relax=True)
        self._filter = SafetyFilter(params, period_us=period_us)
        self.dt = self._filter.dt_s
        if not callable(risk):
            z = float(risk)
            if not 0.0 <= z <= 1.0:
                raise ValueError("risk must be in [0, 1] or a function of time")
            self._risk = lambda t, z=z: z
        else:
            self._risk = risk
        if isinstance(max_steps, bool) or not isinstance(max_steps, numbers.Integral) or max_steps < 1:
            raise ValueError("max_steps must be a positive integer")
        max_steps = int(max_steps)
        self.max_steps = max_steps
        self.lookahead_m = float(lookahead_m)
        self.reach_m = float(reach_m)
        self.perturbation = float(perturbation)
        n = len(self._obstacles)
        self.observation_space = Box(np.full(7 + 3 * n, -np.inf), np.full(7 + 3 * n, np.inf))
        self.action_space = Box(-np.ones(2), np.ones(2))
        self._rng = np.random.default_rng()
        self._state = self._start.copy()
        self._field = self._obstacles.copy()
        self._steps = 0
        self._z = 0.0

    @property
    def obstacles(self):
        """This episode's obstacles (x, y, r, d_base)."""
        return self._field.copy()

    @property
    def state(self):
        """The robot's state [x, y, v, theta]."""
        return self._state.copy()

    def _observe(self):
        rel = self._field[:, :2] - self._state[:2]
        radius = self._field[:, 2] + self._field[:, 3] * self._z
        per = np.column_stack([rel, radius]).ravel()
        head = np.concatenate([self._state, self._goal - self._state[:2], [self._z]])
        return np.concatenate([head, per])

    def _min_distance(self):
        if len(self._field) == 0:
            return math.inf
        d = np.hypot(self._field[:, 0] - self._state[0], self._field[:, 1] - self._state[1]) - self._field[:, 2]
        return float(d.min())

    def reset(self, seed=None, options=None):
        """Starts an episode: (observation, info). seed reseeds the obstacle perturbation."""
        if seed is not None:
            self._rng = np.random.default_rng(seed)
            self.action_space.seed(seed)
        self._filter.reset()
        self._state = self._start.copy()
        self._field = self._obstacles.copy()
        if self.perturbation > 0.0 and len(self._field):
            r = self._field[:, 2:3]
            self._field[:, :2] += self._rng.uniform(-self.perturbation * r, self.perturbation * r, (len(r), 2))
        self._steps = 0
        self._z = float(self._risk(0.0))
        info = {"distance_to_goal_m": float(np.hypot(*(self._goal - self._state[:2]))),
                "min_distance_m": self._min_distance(), "steps": 0}
        return self._observe(), info

    def step(self, action):
        """One control period: (observation, reward, terminated, truncated, info)."""
        try:
            a = np.asarray(action, dtype=np.float64)
        except (TypeError, ValueError):
            raise ValueError("action must be 2 finite numbers") from None
        if a.shape != (2,) or not np.all(np.isfinite(a)):
            raise ValueError("action must be 2 finite numbers, got shape %s" % (a.shape,) if a.shape != (2,)
                             else "action must be 2 finite numbers")
        a = np.clip(a, -1.0, 1.0)
        before = float(np.hypot(*(self._goal - self._state[:2])))
        steer = self._state[:2] + a * self.lookahead_m
        u, info = self._filter.step(self._state, self._goal, self._field, self._walls, self._z, steer_target=steer)
        self._state = _sim.unicycle_flow(self._state, u, self.dt)
        self._steps += 1
        self._z = float(self._risk(self._steps * self.dt))
        after = float(np.hypot(*(self._goal - self._state[:2])))
        inside = self._min_distance()
        reached = after <= self.reach_m
        collided = inside < 0.0
        reward = (before - after) - 0.01 + (10.0 if reached else 0.0) - (10.0 if collided else 0.0)
        terminated = bool(reached or collided)
        truncated = bool(not terminated and self._steps >= self.max_steps)
        out = {"u": u, "u_nom": info.u_nom, "status": info.status, "relaxation": info.relaxation, "h1": info.h1,
               "min_distance_m": inside, "distance_to_goal_m": after, "steps": self._steps, "filter_info": info}
        return self._observe(), float(reward), terminated, truncated, out

    def render(self):
        return None

    def close(self):
        pass
