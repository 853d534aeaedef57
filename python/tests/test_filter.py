# SPDX-License-Identifier: MIT
"""earshot.SafetyFilter: its step against independent oracles (the circle barrier's h1/h2 by
their formula, the QP's optimum by candidate enumeration over the rows it reports, every kept
row holding), the modes, the info object, the resolver, and a closed loop that stays out of
every physical radius."""
import math

import numpy as np
import pytest

import earshot
from earshot import sim
from test_qp import oracle


def box(params):
    return np.array([-params.a_max, -params.omega_max]), np.array([params.a_max, params.omega_max])


def test_package():
    assert earshot.__version__.count(".") == 2
    assert earshot.MAX_OBSTACLES == 16 and earshot.MAX_WALLS == 8 and earshot.qp.MAX_ROWS == 32
    assert earshot.sim.CONTROLLERS == ("nominal", "circular", "elliptical", "circular-plus", "elliptical-plus")


def test_defaults_and_shapes():
    f = earshot.SafetyFilter()
    u, info = f.step([1.0, 1.0, 0.0, 0.0], [5.0, 1.0], [[2.5, 1.0, 0.35, 0.2]], None, 0.0)
    assert u.shape == (2,) and u.dtype == np.float64
    assert info.status == "ok" and info.qp_status == "optimal" and info.relaxation == "none"
    assert info.h1.shape == (1,) and info.rows[0].shape == (1, 2) and info.rows[1].shape == (1,)
    assert set(info.obstacles) >= {"h1", "h2", "lg_h2", "rhs", "semi_major_m", "semi_minor_m", "dropped", "grad_h1"}
    assert info.walls["h1"].shape == (0,)
    assert f.params.mode == "elliptical" and f.dt_s == pytest.approx(0.1)
    assert not info.recovering and not info.fallback_engaged and not info.escaping
    np.testing.assert_array_equal(info.u, u)


def test_nominal_mode_passes_the_nominal_command():
    f = earshot.SafetyFilter(earshot.FilterParams(mode="nominal"))
    u, info = f.step([0, 0, 0.2, 0.3], [3, 1], [[1.0, 0.0, 0.3, 0.0]], None, 0.0)
    np.testing.assert_array_equal(u, info.u_nom)
    # The paper's law: a = -k1 (v - v_des), omega = -k2 wrap(theta - atan2(dy, dx)).
    np.testing.assert_allclose(u, [-(0.2 - 0.5), -(0.3 - math.atan2(1, 3))], atol=1e-6)


def test_circle_barrier_values_by_formula():
    p = earshot.FilterParams(mode="circular", c1=2.0)
    f = earshot.SafetyFilter(p)
    rng = np.random.default_rng(5)
    for _ in range(200):
        state = np.array([rng.uniform(0, 5), rng.uniform(0, 5), rng.uniform(0, 1), rng.uniform(-3, 3)])
        obs = np.array([[rng.uniform(0, 5), rng.uniform(0, 5), rng.uniform(0.2, 0.6), rng.uniform(0, 0.3)]])
        z = float(rng.uniform(0, 1))
        _, info = f.step(state, [6.0, 6.0], obs, None, z)
        if info.status != "ok":
            continue
        d = state[:2] - obs[0, :2]
        radius = obs[0, 2] + obs[0, 3] * z
        h1 = d @ d / radius ** 2 - 1.0
        e = np.array([math.cos(state[3]), math.sin(state[3])])
        h2 = p.c1 * h1 + state[2] * (2.0 * d / radius ** 2) @ e
        assert info.h1[0] == pytest.approx(h1, rel=1e-4, abs=1e-4)
        assert info.h2[0] == pytest.approx(h2, rel=1e-4, abs=1e-4)
        assert info.obstacles["semi_major_m"][0] == pytest.approx(radius, rel=1e-6)


def field(rng, n):
    return np.column_stack([rng.uniform(1, 6, n), rng.uniform(1, 6, n), rng.uniform(0.2, 0.5, n),
                            rng.uniform(0, 0.3, n)])


@pytest.mark.parametrize("mode", ["circular", "elliptical"])
def test_command_is_the_qp_optimum_over_the_reported_rows(mode):
    p = earshot.FilterParams(mode=mode)
    f = earshot.SafetyFilter(p)
    lo, hi = box(p)
    rng = np.random.default_rng(7)
    compared = 0
    for _ in range(400):
        obs = field(rng, int(rng.integers(1, 6)))
        state = np.array([rng.uniform(0, 7), rng.uniform(0, 7), rng.uniform(0, 0.8), rng.uniform(-3, 3)])
        z = float(rng.uniform(0, 1))
        u, info = f.step(state, [7.0, 7.0], obs, None, z)
        if info.status != "ok" or info.relaxation != "none" or np.any(info.h1 < 0):
            continue
        lg, rhs = info.rows
        # Every barrier condition holds at the command (rows the filter left out hold over the box).
        assert np.all(lg @ u >= rhs - 1e-4 * np.maximum(1.0, np.linalg.norm(lg, axis=1)))
        # And it is the optimum over them: the oracle on the rows the filter reports.
        f32 = lambda a: np.asarray(a, np.float32).astype(float)
        ref, ok = oracle(f32(info.u_nom), [1.0, 1.0], f32(lo), f32(hi), f32(lg), f32(rhs))
        assert ok
        np.testing.assert_allclose(u, ref, atol=5e-4)
        compared += 1
    assert compared > 150


def test_invalid_but_finite_input_is_the_products_braking_command():
    f = earshot.SafetyFilter()
    u, info = f.step([1, 1, 0.4, 0], [5, 1], [[2.5, 1.0, -0.3, 0.0]], None, 0.0)  # negative radius
    assert info.status == "invalid_input"
    assert u[1] == 0.0 and u[0] == pytest.approx(-2.5)  # a = clamp(-v/dt), omega = 0
    assert f.faults["invalid_input"] == 1
    _, info = f.step([1, 1, 0.0, 0], [5, 1], None, None, 1.5)  # risk outside [0, 1]
    assert info.status == "invalid_input"


def test_walls_are_barriers():
    f = earshot.SafetyFilter(earshot.FilterParams(relax=True))
    walls = np.array([[3.0, -1.0, 3.0, 3.0, 0.15]])
    u, info = f.step([2.0, 1.0, 0.5, 0.0], [5.0, 1.0], None, walls, 0.0)
    assert info.walls["h1"].shape == (1,)
    assert u[0] < info.u_nom[0]  # braking toward the wall
    # (n, 4) walls take the default clearance.
    _, info4 = f.step([2.0, 1.0, 0.5, 0.0], [5.0, 1.0], None, walls[:, :4], 0.0)
    assert info4.walls["semi_minor_m"][0] == pytest.approx(0.1)


def test_params_from_dict_and_kwargs():
    a = earshot.SafetyFilter({"mode": "circular", "c1": 2.5, "relax": True})
    b = earshot.SafetyFilter(earshot.FilterParams(mode="circular", c1=2.5, relax=True))
    assert a.params.c1 == 2.5 and a.params.relax and a.params.mode == "circular"
    s = [1.0, 1.0, 0.3, 0.2]
    obs = [[2.0, 1.2, 0.4, 0.2]]
    np.testing.assert_array_equal(a.step(s, [5, 1], obs, None, 0.5)[0], b.step(s, [5, 1], obs, None, 0.5)[0])
    p = earshot.FilterParams(qp_weight=(2.0, 0.5), law="scheduled", aspect=2.0)
    assert p.qp_weight == (2.0, 0.5) and p.law == "scheduled" and "aspect=2" in repr(p)


def test_results_held_are_never_overwritten():
    # step() refills result objects only nobody else holds; every one kept stays as returned.
    f = earshot.SafetyFilter()
    kept = []
    for k in range(6):
        u, info = f.step([1 + 0.2 * k, 1, 0.1 * k, 0], [5, 1], [[2.5, 1, 0.35, 0.2]], None, k / 5)
        kept.append((u, u.copy(), info, info.h1.copy(), info.u.copy()))
    for u, u_copy, info, h1, info_u in kept:
        np.testing.assert_array_equal(u, u_copy)
        np.testing.assert_array_equal(info.h1, h1)
        np.testing.assert_array_equal(info.u, info_u)
    assert len({id(u) for u, *_ in kept}) == 6 and len({id(i) for _, _, i, *_ in kept}) == 6


def test_resolver_escapes_a_deadlock():
    # Head-on into an obstacle on the line to the goal: the paper filter stalls in front of it.
    obs = [[3.0, 1.0, 0.4, 0.0]]
    for resolve in (False, True):
        f = earshot.SafetyFilter(earshot.FilterParams(mode="circular", relax=True), resolve_deadlocks=resolve)
        state = np.array([1.0, 1.0, 0.0, 0.0])
        escaping = False
        closest = math.inf
        for _ in range(400):
            u, info = f.step(state, [5.0, 1.0], obs, None, 0.0)
            escaping = escaping or info.escaping
            state = sim.unicycle_flow(state, u, 0.1)
            closest = min(closest, np.hypot(state[0] - 5.0, state[1] - 1.0))
        reached = closest < 0.25  # (the paper's law does not stop at the goal: it circles it)
        assert reached == resolve, resolve
        assert escaping == resolve
        assert (f.escapes > 0) == resolve


def test_closed_loop_stays_out_of_every_physical_radius():
    rng = np.random.default_rng(3)
    for mode in ("circular", "elliptical"):
        f = earshot.SafetyFilter(earshot.FilterParams(mode=mode, relax=True, hold_margin_m=0.005),
                                 resolve_deadlocks=True)
        for episode in range(4):
            obs = field(rng, 6)
            obs = obs[np.hypot(obs[:, 0] - 0.0, obs[:, 1] - 0.0) > obs[:, 2] + obs[:, 3] + 0.5]
            state = np.zeros(4)
            f.reset()
            for k in range(300):
                z = 1.0 if (k // 40) % 2 else 0.0
                u, info = f.step(state, [7.0, 7.0], obs, None, z, risk_rate=0.0)
                state = sim.unicycle_flow(state, u, 0.1)
                d = np.hypot(obs[:, 0] - state[0], obs[:, 1] - state[1]) - obs[:, 2]
                assert d.min() > 0.0, (mode, episode, k)


def test_unicycle_flow_matches_closed_form():
    s = sim.unicycle_flow([0.0, 0.0, 1.0, 0.0], [0.0, 0.0], 0.5)
    np.testing.assert_allclose(s, [0.5, 0.0, 1.0, 0.0])
    s = sim.unicycle_flow([0.0, 0.0, 1.0, 0.0], [0.0, 1.0], math.pi)  # half a unit circle
    np.testing.assert_allclose(s, [0.0, 2.0, 1.0, math.pi], atol=1e-12)


@pytest.mark.parametrize("mode", ["circular", "elliptical"])
def test_step_replays_the_simulators_control_loop_bit_for_bit(scenarios, mode):
    # The paper's controllers in earshot-sim's loop are SafetyFilter::step on the odometry state,
    # the current waypoint, the trial's obstacles and z: stepping a filter from Python through a
    # traced trial's records gives every command the loop sent, to the bit.
    path = scenarios / "paper-s2.toml"
    scenario = sim.load_scenario(path)
    c = scenario["controller"]
    waypoints = np.array(scenario["waypoints"])
    res = sim.run(path, trials=3, seed=3, trace=True, controllers=mode)
    for t, trace in res.traces[mode].items():
        f = earshot.SafetyFilter(
            earshot.FilterParams(mode=mode, c1=c["c1"], c2=c["c2"], aspect=c["aspect"], k1=c["k1"], k2=c["k2"],
                                 v_des_mps=c["v_des_mps"], a_max=c["a_max"], omega_max=c["omega_max"]),
            period_us=round(c["dt_s"] * 1e6))
        filtered = 0
        for k in range(len(trace["tick"])):
            w = trace["waypoint_index"][k]
            if w >= len(waypoints):  # every waypoint reached: the loop brakes without the filter
                continue
            u, info = f.step(trace["state"][k], waypoints[w], trace["obstacles"], None, trace["z"][k])
            assert np.array_equal(u.astype(np.float32), trace["u"][k]), (t, k)
            assert np.array_equal(info.h1.astype(np.float32), trace["h1"][k]), (t, k)
            filtered += 1
        assert filtered >= len(trace["tick"]) - 1


def test_steer_target_moves_the_nominal_heading_not_the_ellipses():
    """The nominal law turns toward steer_target (left of the robot, omega > 0), while the
    ellipse stays aligned with target: its phi is the obstacle-to-target direction."""
    f = earshot.SafetyFilter(earshot.FilterParams(mode="elliptical"))
    state, target, obstacle = [0.0, 0.0, 0.3, 0.0], [5.0, 0.0], [[2.0, 1.0, 0.3, 0.0]]
    _, plain = f.step(state, target, obstacles=obstacle)
    f.reset()
    _, steered = f.step(state, target, obstacles=obstacle, steer_target=[0.0, 5.0])
    assert abs(plain.u_nom[1]) < 1e-6 and steered.u_nom[1] > 0.5
    assert steered.steer_override and np.allclose(steered.steer_target, [0.0, 5.0])
    phi = math.atan2(0.0 - 1.0, 5.0 - 2.0)
    assert steered.obstacles["phi_rad"][0] == pytest.approx(phi, abs=1e-6)
    assert plain.obstacles["phi_rad"][0] == pytest.approx(phi, abs=1e-6)


def test_scheduled_law_stops_at_the_goal_only_when_asked():
    params = earshot.FilterParams(mode="nominal", law="scheduled")
    # 0.05 m short of the goal at v_des = 0.5 m/s: the stopping profile sqrt(a_max d) = 0.35 m/s
    # is below the speed, so the law brakes; without stop_at_goal it holds v_des.
    state, goal = [1.95, 0.0, 0.5, 0.0], [2.0, 0.0]
    go, _ = earshot.SafetyFilter(params).step(state, goal)
    stop, _ = earshot.SafetyFilter(params).step(state, goal, stop_at_goal=True)
    assert go[0] == 0.0 and stop[0] < -1.0


def test_v_command_is_v_plus_a_dt():
    f = earshot.SafetyFilter(earshot.FilterParams(mode="circular"), period_us=50000)
    u, info = f.step([2.6, 2.7, 0.5, 0.0], [8.0, 2.75], obstacles=[[3.5, 2.75, 0.4, 0.0]])
    assert info.dt_s == pytest.approx(0.05)
    assert info.v_command_mps == pytest.approx(np.float32(0.5) + np.float32(u[0]) * np.float32(0.05), abs=1e-6)
    assert info.inflation_scale == pytest.approx(1.0)
