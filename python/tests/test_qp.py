# SPDX-License-Identifier: MIT
"""earshot.qp.solve against an exact, independent oracle: the optimum of a 2-variable QP with a
diagonal weight over a polygon is one of a few candidates (the unconstrained optimum, the
weighted projection onto each constraint line, the intersection of each pair of lines), so the
cheapest feasible candidate is the optimum."""
import itertools

import numpy as np
import pytest

from earshot import qp


def oracle(target, weight, lower, upper, normals, offsets, tol=1e-7):
    """(u, feasible) by candidate enumeration in float64."""
    t = np.asarray(target, float)
    w = np.asarray(weight, float)
    lines = [(np.asarray(n, float), float(o)) for n, o in zip(normals, offsets)]
    for i in range(2):  # the box as rows
        e = np.zeros(2)
        e[i] = 1.0
        lines.append((e, float(lower[i])))
        lines.append((-e, -float(upper[i])))

    def feasible(u):
        return all(n @ u >= o - tol * max(1.0, np.linalg.norm(n)) for n, o in lines)

    cands = [t]
    winv = 1.0 / w
    for n, o in lines:
        nn = n @ (winv * n)
        if nn > 1e-12:  # weighted projection of t onto n . u = o
            cands.append(t + winv * n * (o - n @ t) / nn)
    for (n1, o1), (n2, o2) in itertools.combinations(lines, 2):
        m = np.array([n1, n2])
        if abs(np.linalg.det(m)) > 1e-9:
            cands.append(np.linalg.solve(m, [o1, o2]))
    best = None
    for u in cands:
        if feasible(u):
            cost = ((u - t) ** 2 * w).sum()
            if best is None or cost < best[0]:
                best = (cost, u)
    return (None, False) if best is None else (best[1], True)


def test_unconstrained_is_the_target_clamped():
    r = qp.solve([0.3, -2.0])
    assert r.status == "optimal"
    np.testing.assert_array_equal(r.u, [np.float32(0.3), -1.0])
    assert r.dropped_mask == 0 and r.dropped == 0


def test_one_row_projection_is_exact():
    r = qp.solve([0.0, 0.0], normals=[[1.0, 1.0]], offsets=[1.0])
    assert r.status == "optimal"
    np.testing.assert_allclose(r.u, [0.5, 0.5], atol=1e-6)


def test_random_problems_match_the_oracle():
    rng = np.random.default_rng(12)
    checked = 0
    for _ in range(3000):
        m = int(rng.integers(0, 9))
        target = rng.uniform(-3, 3, 2)
        weight = rng.uniform(0.2, 5.0, 2)
        lower = rng.uniform(-2.0, -0.2, 2)
        upper = rng.uniform(0.2, 2.0, 2)
        normals = rng.normal(size=(m, 2))
        offsets = rng.uniform(-2.0, 0.5, m)
        r = qp.solve(target, weight, lower, upper, normals, offsets)
        # The oracle on the float32 data the solver sees.
        f = lambda a: np.asarray(a, np.float32).astype(float)
        u, ok = oracle(f(target), f(weight), f(lower), f(upper), f(normals), f(offsets))
        if r.status == "optimal":
            assert ok
            # Every row holds within the solver's documented feasibility tolerance.
            for n, o in zip(f(normals), f(offsets)):
                assert n @ r.u >= o - 1e-4 * max(1.0, np.linalg.norm(n))
            assert np.all(r.u >= f(lower) - 1e-6) and np.all(r.u <= f(upper) + 1e-6)
            np.testing.assert_allclose(r.u, u, atol=2e-4)
            checked += 1
        else:
            assert r.status == "infeasible"
            assert r.dropped >= 1 and r.dropped_mask != 0
            # Close to infeasible at the oracle's tolerance too (the solver is not more permissive).
            u_tight, ok_tight = oracle(f(target), f(weight), f(lower), f(upper), f(normals), f(offsets), tol=-1e-4)
            assert not ok_tight
    assert checked > 1500


def test_infeasible_drops_the_later_row():
    r = qp.solve([0, 0], normals=[[1, 0], [-1, 0]], offsets=[0.5, 0.5])
    assert r.status == "infeasible"
    assert r.dropped_mask == 0b10
    np.testing.assert_allclose(r.u, [0.5, 0.0], atol=1e-6)


def test_bad_weights_are_the_products_invalid_input():
    r = qp.solve([0.5, 0.5], weight=[0.0, 1.0])
    assert r.status == "invalid_input"


def test_float32_and_float64_arrays_give_the_same_result():
    n = np.array([[1.0, 0.3], [-0.2, 1.0]])
    o = np.array([0.1, -0.4])
    a = qp.solve([0.9, -0.9], normals=n, offsets=o)
    b = qp.solve(np.float32([0.9, -0.9]), normals=n.astype(np.float32), offsets=o.astype(np.float32))
    np.testing.assert_array_equal(a.u, b.u)
    # A strided (non-contiguous) view is read in place.
    wide = np.zeros((2, 4))
    wide[:, ::2] = n
    c = qp.solve([0.9, -0.9], normals=wide[:, ::2], offsets=o)
    np.testing.assert_array_equal(a.u, c.u)


@pytest.mark.parametrize("rows", [33, 40])
def test_too_many_rows(rows):
    with pytest.raises(ValueError, match="at most 32"):
        qp.solve([0, 0], normals=np.ones((rows, 2)), offsets=np.zeros(rows))
