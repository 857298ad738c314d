"""Tests for shapemorph.geometry.refinement: vertex parameters of a refined polyline on the coarse one."""

import numpy as np
import pytest

from shapemorph.errors import MatchingError
from shapemorph.geometry.refinement import compose_params, refined_params, rows_at

SQUARE = np.array([[0, 0], [4, 0], [4, 4], [0, 4]], float)


def test_original_vertices_get_integers_and_inserted_ones_their_edge_fraction():
    refined = np.array([[4, 4], [2, 4], [0, 4], [0, 0], [1, 0], [4, 0], [4, 1]], float)  # starts elsewhere
    p = refined_params(SQUARE, refined, True)
    np.testing.assert_array_equal(p, [2, 2.5, 3, 0, 0.25, 1, 1.25])


def test_a_coarse_vertex_missing_from_the_refined_one_is_walked_over():
    refined = np.array([[0, 0], [4, 0], [4, 4], [1, 4]], float)  # (0, 4) dropped, (1, 4) inserted
    p = refined_params(SQUARE, refined, True)
    np.testing.assert_allclose(p, [0, 1, 2, 2.75])


def test_open_polylines_and_no_shared_vertex():
    line = np.array([[0, 0], [1, 0], [3, 0]], float)
    np.testing.assert_allclose(refined_params(line, np.array([[0, 0], [2, 0], [3, 0]], float), False), [0, 1.5, 2])
    with pytest.raises(MatchingError):
        refined_params(line, np.array([[0.5, 0], [2, 0]]), False)


def test_composition_and_rows_place_points_exactly_on_moved_copies():
    p = np.array([3.0, 0.5, 3.5])
    q = compose_params(p, np.array([0.0, 1.0, 0.0]), np.array([0.0, 0.5, 0.5]), 4, True)
    np.testing.assert_allclose(q, [3.0, 0.75, 3.75])
    a, b, f = rows_at(q, 4, True)
    np.testing.assert_array_equal(a, [3, 0, 3])
    np.testing.assert_array_equal(b, [0, 1, 0])
    moved = SQUARE * 3 + 1
    pts = moved[a] + f[:, None] * (moved[b] - moved[a])
    np.testing.assert_array_equal(pts[0], moved[3])  # integer parameters: the vertex itself
    np.testing.assert_allclose(pts[1], [1 + 9, 1])
