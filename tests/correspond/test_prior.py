import numpy as np
import pytest

from shapemorph.correspond.prior import global_alignment, open_alignment
from shapemorph.geometry import resample_uniform


def rot(deg):
    a = np.deg2rad(deg)
    return np.array([[np.cos(a), -np.sin(a)], [np.sin(a), np.cos(a)]])


def star(n=5, inner=0.4):
    t = np.linspace(0, 2 * np.pi, 2 * n, endpoint=False)
    r = np.where(np.arange(2 * n) % 2 == 0, 1.0, inner)
    return np.c_[r * np.cos(t), r * np.sin(t)]


def blob():
    t = np.linspace(0, 2 * np.pi, 300, endpoint=False)
    r = 1 + 0.3 * np.cos(3 * t) + 0.2 * np.sin(2 * t)
    return np.c_[r * np.cos(t), r * np.sin(t)]


@pytest.mark.parametrize("deg", [-120, -45, 0, 30, 100])
@pytest.mark.parametrize("start", [0.0, 0.37])
def test_prior_recovers_rotation_scale_and_offset(deg, start):
    P = blob()
    Q = resample_uniform(P, True, 211, offset=start) @ rot(deg).T * 1.7 + [3, -2]
    g = global_alignment(P, Q)
    assert np.rad2deg(g.rotation_rad) == pytest.approx(deg, abs=0.5)
    assert g.scale == pytest.approx(1.7, rel=1e-2)
    # source parameter `start` is target parameter 0
    assert min(abs(g.target_param(start)), 1 - abs(g.target_param(start))) < 2e-3
    assert g.residual < 1e-3


def test_symmetric_star_resolves_to_least_rotation():
    P = star()
    Q = resample_uniform(P, True, 97, offset=0.3) @ rot(10).T
    g = global_alignment(P, Q)
    assert np.rad2deg(g.rotation_rad) == pytest.approx(10, abs=1.0)


def test_circle_prior_prefers_no_rotation():
    t = np.linspace(0, 2 * np.pi, 200, endpoint=False)
    C = np.c_[np.cos(t), np.sin(t)]
    g = global_alignment(C, np.roll(C, 37, axis=0) * 2)
    assert abs(g.rotation_rad) < np.deg2rad(2)


def test_open_alignment_fits_rotation():
    x = np.linspace(0, 1, 40)
    P = np.c_[x, x**2]
    g = open_alignment(P, P @ rot(30).T * 2)
    assert np.rad2deg(g.rotation_rad) == pytest.approx(30, abs=1e-6)
    assert g.scale == pytest.approx(2, rel=1e-9)
