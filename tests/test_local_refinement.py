"""Per-panel refinement of the frequency integration (integration.IntegrationPlan.integrate).

A lightly damped mode (Smith's S7/S8 seat with its centring springs: damping ratio ~0.015) needs
fine panels at its resonance only; every other panel stays on the first grid. These tests check
the grids nest, a refined result is as accurate as a dense one and its estimate bounds its
error, a configuration's result does not depend on its batch, and the network impedance's
written-out Schur complements equal a dense one.
"""
import numpy as np
import pytest

from ridecomfort import networks
from ridecomfort.frequency import evaluate, integration_plan
from ridecomfort.iso8608 import Road
from ridecomfort.model import nodal_impedance, nodal_pattern
from ridecomfort.quadrature import NODES, panel_grid, refined_grid
from ridecomfort.vehicles.tractor_semitrailer import tractor_semitrailer

ROAD = Road.iso("A")
SPEED = 90 / 3.6
SPRINGS = {"k1": 15000.0, "k2": 8000.0, "k3": 40000.0}        # [N/m], as bench_networks.py


def _seat_values(n, seed=4):
    """n random seats [SI]: k_sz 4-16 kN/m, c_sz 300-1500 N s/m, b_sz 20-120 kg."""
    rng = np.random.default_rng(seed)
    return {"k_sz": rng.uniform(4e3, 16e3, n), "c_sz": rng.uniform(300.0, 1500.0, n),
            "b_sz": rng.uniform(20.0, 120.0, n)}


def _seat_model(layout, values):
    net = {"seat vertical": networks.smith_layout(layout, k="k_sz", c="c_sz", b="b_sz",
                                                  **SPRINGS)}
    return tractor_semitrailer(networks=net, **values)


def test_a_level_splits_every_first_panel_into_equal_panels_in_order():
    bands = (("comfort", 0.5, 80.0), ("road", 0.25, 250.0))
    coarse = panel_grid(bands, 8.0, 16.0)
    for level in (1, 2, 3):
        grid = refined_grid(bands, 8.0, 16.0, level)
        split = 2**level
        assert grid.edges.size - 1 == split * (coarse.edges.size - 1)
        np.testing.assert_array_equal(grid.edges[::split], coarse.edges)
        widths = np.diff(grid.edges).reshape(-1, split)
        np.testing.assert_allclose(widths, widths[:, :1].repeat(split, 1), rtol=1e-12)
        size = NODES.size * split                                     # a first panel's nodes
        for p in (0, 7, coarse.edges.size - 2):
            f = grid.f[p * size:(p + 1) * size]
            assert coarse.edges[p] < f.min() and f.max() < coarse.edges[p + 1]
        for name, lo, hi in bands:                                   # the integral of 1
            assert grid.weights[name].sum() == pytest.approx(hi - lo, rel=1e-13)


def test_a_lightly_damped_seat_is_refined_at_its_resonance_alone_and_is_accurate():
    model = _seat_model("S8", _seat_values(6))
    ev = evaluate(model, SPEED, ROAD)
    plan = integration_plan(model, SPEED, ROAD)
    deepest = ev.details["grid_level"]
    assert np.all(deepest >= 1) and deepest.max() >= 3  # a sharp resonance: finer panels ...
    # ... only where it is: far fewer nodes than the whole grids up to that level
    whole = np.array([sum(plan.node_count(lv) for lv in range(d + 1)) for d in deepest])
    assert np.all(ev.details["nodes"] < 0.5 * whole)
    local = evaluate(model, SPEED, ROAD, engine="direct", tol=1e-10)
    dense = evaluate(model, SPEED, ROAD, engine="direct", tol=1e-12, panels_per_decade=64.0)
    assert np.all(dense.details["nodes"] > local.details["nodes"])    # another grid, finer
    for k in ev.metrics:
        # refined panels converge to the dense grid's value
        np.testing.assert_allclose(local.metrics[k], dense.metrics[k], rtol=1e-9, err_msg=k)
        err = np.abs(ev.metrics[k] / dense.metrics[k] - 1)
        assert err.max() <= 1e-4, k
        assert np.all(err <= ev.details["error"] + 1e-12), k       # the estimate is a bound


@pytest.mark.parametrize("engine", ["update", "modal"])
def test_a_refined_configuration_does_not_depend_on_its_batch(engine):
    values = _seat_values(40)
    model = _seat_model("S7", values)
    whole = evaluate(model, SPEED, ROAD, engine=engine, threads=1)
    assert np.unique(whole.details["grid_level"]).size > 1    # refined, to different depths
    two = evaluate(model, SPEED, ROAD, engine=engine, threads=2)
    alone = evaluate(_seat_model("S7", {k: v[20:23] for k, v in values.items()}), SPEED, ROAD,
                     engine=engine)
    for k in whole.metrics:
        np.testing.assert_array_equal(two.metrics[k], whole.metrics[k])
        np.testing.assert_array_equal(alone.metrics[k], whole.metrics[k][20:23])
    np.testing.assert_array_equal(alone.details["nodes"], whole.details["nodes"][20:23])


def _nodal(links, N, n, rng):
    """Random nodal K, C, B (n, N, N) of ``links`` ((i, j), has_k, has_c, has_b)."""
    mats = [np.zeros((n, N, N)) for _ in range(3)]
    for (i, j), *has in links:
        for X, h in zip(mats, has):
            if h:
                v = rng.uniform(0.5, 2.0, n) * 10.0 ** rng.uniform(1, 4)
                X[:, i, i] += v
                X[:, j, j] += v
                X[:, i, j] -= v
                X[:, j, i] -= v
    return mats


@pytest.mark.parametrize("links", [
    # one internal node (Maxwell: a spring in series with a damper, in parallel with a spring)
    [((0, 1), 1, 0, 0), ((0, 2), 1, 0, 0), ((2, 1), 0, 1, 0)],
    # a chain 0 - 2 - 3 - 1 (S7)
    [((0, 1), 1, 0, 0), ((0, 2), 1, 0, 0), ((2, 3), 1, 1, 0), ((3, 1), 1, 0, 1)],
    # a fork: two internal nodes on the terminals, not on each other
    [((0, 2), 1, 0, 0), ((2, 1), 0, 1, 0), ((0, 3), 1, 0, 0), ((3, 1), 0, 0, 1)],
    # both nodes on terminal 0 and on each other (the general 2-node case)
    [((0, 2), 1, 0, 0), ((0, 3), 0, 1, 0), ((2, 3), 1, 0, 1), ((2, 1), 0, 1, 0),
     ((3, 1), 1, 0, 0)],
    # three internal nodes (the solve)
    [((0, 2), 1, 0, 0), ((2, 3), 0, 1, 0), ((3, 4), 1, 0, 1), ((4, 1), 1, 1, 0)],
])
def test_the_network_impedance_is_the_schur_complement_of_its_internal_nodes(links):
    rng = np.random.default_rng(8)
    N = 1 + max(max(pair) for pair, *_ in links)
    K, C, B = _nodal(links, N, 5, rng)
    w = np.geomspace(0.3, 1500.0, 40)
    z = nodal_impedance(K, C, B, w, nodal_pattern(K, C, B))
    Z = K[:, None] + 1j * w[:, None, None] * C[:, None] - w[:, None, None]**2 * B[:, None]
    inner = Z[..., 2:, 2:]
    ref = Z[..., 0, 0] - np.einsum("bfi,bfi->bf", Z[..., 0, 2:],
                                   np.linalg.solve(inner, Z[..., 2:, 0:1])[..., 0])
    np.testing.assert_allclose(z, ref, rtol=1e-11, atol=1e-11 * np.abs(ref).max())
    np.testing.assert_array_equal(nodal_impedance(K, C, B, w), z)      # the pattern found here
