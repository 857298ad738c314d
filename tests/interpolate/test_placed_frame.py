"""The intrinsic frame placed without tumbling: exact ends, steady turn, steady size."""

from __future__ import annotations

import numpy as np
import pytest

from shapemorph.geometry.contour import area_centroid
from shapemorph.geometry.similarity import rms_radius
from shapemorph.interpolate.arap import FrameInterpolator
from shapemorph.interpolate.placed_frame import PlacedFrame


def _blob(k: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    ang = np.sort(rng.uniform(0, 2 * np.pi, k))
    r = rng.uniform(0.5, 1.0, k)
    return np.column_stack([r * np.cos(ang), r * np.sin(ang)])


def _rot(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def _frame(P, Q, reference=0.0):
    chains = [(0, len(P), True)]
    return PlacedFrame(P, Q, FrameInterpolator(P, Q, chains=chains), chains, reference)


def _turn(F, P):
    """Least-squares rotation of each frame onto P through the vertex correspondence."""
    z = (P - P.mean(0)) @ np.array([1, 1j])
    w = (F - F.mean(1, keepdims=True)) @ np.array([1, 1j])
    return np.angle(w @ np.conj(z))


@pytest.mark.parametrize("seed", range(5))
def test_ends_are_exact(seed):
    P, Q = _blob(12, seed), _blob(12, seed + 50) * 3.0 + [4.0, -1.0]
    F = _frame(P, Q)(np.array([0.0, 0.3, 1.0]))
    np.testing.assert_array_equal(F[0], P)
    np.testing.assert_array_equal(F[-1], Q)
    assert np.isfinite(F).all()


@pytest.mark.parametrize("deg", [0.0, 45.0, 130.0, -100.0])
def test_a_turned_scaled_copy_turns_rigidly_and_steadily(deg):
    P = _blob(15, 3)
    Q = 2.5 * P @ _rot(deg).T + [3.0, 1.0]
    ts = np.linspace(0, 1, 11)
    F = _frame(P, Q, np.radians(deg))(ts)
    for t, f in zip(ts, F):
        # Every frame is the source turned by t * deg and scaled by (1 - t) + 2.5 t about its area
        # centroid, which runs straight from the source's to the target's.
        g, h = area_centroid(P), area_centroid(Q)
        want = ((1 - t) + 2.5 * t) * (P - g) @ _rot(t * deg).T + (1 - t) * g + t * h
        np.testing.assert_allclose(f, want, atol=1e-9)


@pytest.mark.parametrize("seed", range(5))
def test_two_shapes_drawn_upright_turn_steadily_and_grow_steadily(seed):
    P, Q = _blob(14, seed), 4.0 * _blob(14, seed + 7)
    ts = np.linspace(0, 1, 21)
    F = _frame(P, Q)(ts)
    turn = _turn(F, P)
    # The turn is t times the end's turn: no tumbling on the way.
    np.testing.assert_allclose(turn, ts * turn[-1], atol=1e-9)
    # The size (root mean square radius) follows the linear blend of the ends' sizes.
    sizes = np.array([rms_radius(f) for f in F])
    np.testing.assert_allclose(sizes, (1 - ts) * rms_radius(P) + ts * rms_radius(Q), rtol=1e-9)


def test_shared_vertices_outside_chains_follow_the_mesh():
    P, Q = _blob(8, 1), _blob(8, 2) + [1.0, 0.0]
    P2, Q2 = np.vstack([P, [[3.0, 3.0]]]), np.vstack([Q, [[4.0, 2.0]]])
    chains = [(0, 8, True)]
    mesh = FrameInterpolator(P2, Q2, chains=chains, fill_triangles=[[0, 1, 8]])
    F = PlacedFrame(P2, Q2, mesh, chains, 0.0)(np.linspace(0, 1, 5))
    np.testing.assert_allclose(F[:, 8], mesh(np.linspace(0, 1, 5))[:, 8])
