"""Channel networks: Strahler orders, heads, bifurcation angles and valley widths on hand-built
networks and analytic surfaces."""

from __future__ import annotations

import numpy as np
import pytest

from landvar.variational.channels import (
    bifurcation_angles,
    channel_mask,
    channel_statistics,
    strahler_orders,
    valley_width,
)

NX = NY = 9


def node(r: int, c: int) -> int:
    return r * NX + c


def y_network():
    """A trunk up column 4 from the outlet (0, 4), forking at (3, 4) into two diagonal
    tributaries to (6, 1) and (6, 7), and a one-node side branch (2, 3) -> (2, 4)."""
    rec = np.full(NX * NY, -1, dtype=np.int64)
    links = [((1, 4), (0, 4)), ((2, 4), (1, 4)), ((3, 4), (2, 4)), ((2, 3), (2, 4))]
    links += [((4, 3), (3, 4)), ((5, 2), (4, 3)), ((6, 1), (5, 2))]
    links += [((4, 5), (3, 4)), ((5, 6), (4, 5)), ((6, 7), (5, 6))]
    for a, b in links:
        rec[node(*a)] = node(*b)
    channel = np.zeros(NX * NY, dtype=bool)
    channel[[node(*a) for a, _ in links]] = True
    return rec, channel


def test_strahler_orders_of_a_fork():
    rec, channel = y_network()
    order = strahler_orders(rec, channel)
    # heads are first order; two first-order tributaries make the trunk second order; the
    # side branch joining a second-order stem does not raise it
    for head in ((6, 1), (6, 7), (2, 3)):
        assert order[node(*head)] == 1
    assert order[node(4, 3)] == order[node(4, 5)] == 1
    assert order[node(3, 4)] == order[node(2, 4)] == order[node(1, 4)] == 2
    assert order[node(0, 4)] == 0  # the outlet is not a channel node
    assert order[~channel].max() == 0


def test_bifurcation_angle_of_a_right_angle_fork():
    # the fork at (3, 4): tributary ends (6, 1) and (6, 7) lie at (−3, +3) and (+3, +3): 90°;
    # the side branch at (2, 4): the trunk's stem (reach 5 ends at (6, 1), the larger
    # tributary; a tie goes to the first listed donor) against (2, 3)
    rec, channel = y_network()
    angles = np.sort(bifurcation_angles(rec, channel, NX))
    trunk = np.array([1 - 4, 6 - 2])  # (6, 1) seen from (2, 4), x then y
    side = np.array([3 - 4, 0])  # (2, 3)
    expected = np.degrees(np.arccos(trunk @ side / np.linalg.norm(trunk) / np.linalg.norm(side)))
    assert expected == pytest.approx(53.130102354, abs=1e-9)  # cos = 3/5
    np.testing.assert_allclose(angles, [expected, 90.0], rtol=0, atol=1e-12)
    # over one link only the neighbours count: (3, 4) and (2, 3) seen from (2, 4) are at 90°,
    # and (4, 3), (4, 5) from (3, 4) too
    np.testing.assert_allclose(bifurcation_angles(rec, channel, NX, reach=1), [90.0, 90.0])
    # channel_statistics passes its reach on (threshold 0.5 m: every routed node of the fork)
    stats = channel_statistics(rec, (NY, NX), 1.0, 0.5, reach=1)
    assert stats["bifurcation_angle_mean"] == pytest.approx(90.0, abs=1e-12)
    assert channel_statistics(rec, (NY, NX), 1.0, 0.5)["bifurcation_angle_mean"] == (
        pytest.approx((expected + 90.0) / 2, abs=1e-12)
    )


def test_channel_mask_and_statistics_on_a_line():
    # a single line of 7 routed nodes draining to the outlet (0, 4): D8 areas 1 ... 7 cells,
    # a = A / dx = n dx; threshold 4.5 m at dx = 1 keeps the lowest three nodes (a = 5, 6, 7)
    rec = np.full(NX * NY, -1, dtype=np.int64)
    for r in range(1, 8):
        rec[node(r, 4)] = node(r - 1, 4)
    mask = channel_mask(rec, 1.0, 4.5)
    assert sorted(np.nonzero(mask)[0]) == [node(1, 4), node(2, 4), node(3, 4)]
    stats = channel_statistics(rec, (NY, NX), 1.0, 4.5)
    assert stats["channel_nodes"] == 3 and stats["channel_heads"] == 1
    assert stats["strahler_max"] == 1 and stats["confluences"] == 0
    assert np.isnan(stats["bifurcation_angle_mean"])
    # at dx = 2 the same nodes carry a = 2n m: threshold 9 m keeps the same three
    assert np.array_equal(channel_mask(rec, 2.0, 9.0), mask)


def test_validation():
    rec, channel = y_network()
    bad = channel.copy()
    bad[node(2, 4)] = False  # (3, 4) would drain into a routed non-channel node
    with pytest.raises(ValueError, match="not a channel node"):
        strahler_orders(rec, bad)
    loop = rec.copy()
    loop[node(1, 4)] = node(2, 4)
    with pytest.raises(ValueError, match="cycle"):
        strahler_orders(loop, channel)
    with pytest.raises(ValueError, match="reach"):
        bifurcation_angles(rec, channel, NX, reach=0)
    with pytest.raises(ValueError, match="shape"):
        channel_statistics(rec, (3, 3), 1.0, 1.0)
    with pytest.raises(ValueError, match="reach"):
        channel_statistics(rec, (NY, NX), 1.0, 1.0, reach=0)


def trough(dx: float, half_width: float = 10.3, lx: float = 30.0, ly: float = 40.0):
    """h = -cos(π u / (2 w)), u = y - ly/2: concave up exactly where |u| < w (the 5-point
    second difference of cos(k r) is 2(cos k - 1) cos(k r), so its sign is cos's), with a
    hand-built channel along the floor row u = 0 flowing to the outlet column x = 0."""
    ny, nx = round(ly / dx) + 1, round(lx / dx) + 1
    u = np.arange(ny)[:, None] * dx - ly / 2
    h = np.repeat(-np.cos(np.pi * u / (2 * half_width)), nx, axis=1)
    rec = np.full(ny * nx, -1, dtype=np.int64)
    r0 = (ny - 1) // 2
    for c in range(1, nx - 1):
        rec[r0 * nx + c] = r0 * nx + c - 1
    return h, rec, nx, ny


def test_valley_width_counts_the_concave_band_over_the_channel_length():
    h, rec, nx, ny = trough(1.0)
    out = valley_width(h, rec, 1.0, 1e-9)
    # rows |u| < 10.3 m at dx = 1 m: u = -10 ... 10, 21 rows of nx - 2 interior columns
    assert out["valley_area"] == 21 * (nx - 2)
    assert out["channel_length"] == nx - 2  # one cardinal link per channel node
    assert out["valley_width"] == pytest.approx(21.0, rel=1e-12)


@pytest.mark.parametrize("dx", [1.0, 0.5, 0.25, 0.125])
def test_valley_width_converges_to_the_band_width_under_refinement(dx):
    # the band holds the rows with |u| < w: between 2w/dx - 1 and 2w/dx + 1 of them, so the
    # width is 2w within one cell at every dx (a physical-unit statistic)
    h, rec, _, _ = trough(dx)
    assert abs(valley_width(h, rec, dx, 1e-9)["valley_width"] - 2 * 10.3) <= dx


def test_diagonal_links_count_root_two_cells_and_no_channel_gives_nan():
    n = 7
    h = np.zeros((n, n))
    rec = np.full(n * n, -1, dtype=np.int64)
    for k in range(1, n - 1):  # (k, k) -> (k - 1, k - 1), the outlet at the corner
        rec[k * n + k] = (k - 1) * n + (k - 1)
    out = valley_width(h, rec, 2.0, 1e-9)
    assert out["channel_length"] == pytest.approx((n - 2) * np.sqrt(2.0) * 2.0, rel=1e-12)
    assert out["valley_area"] == 0.0  # a flat surface has no concave node
    flat = valley_width(h, np.full(n * n, -1, dtype=np.int64), 2.0, 1e-9)
    assert flat["channel_length"] == 0.0 and np.isnan(flat["valley_width"])
    with pytest.raises(ValueError, match="receivers has"):
        valley_width(h, rec[:-1], 2.0, 1e-9)
