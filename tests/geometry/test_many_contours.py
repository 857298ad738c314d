"""Many small contours are checked in one pass, with the results of the one-contour functions."""

import numpy as np
import pytest

from shapemorph.errors import InvalidShapeError
from shapemorph.geometry import contour as contour_module
from shapemorph.geometry.contour import Contour, as_contour, as_contours, orientation, orientations


def _zoo(rng: np.random.Generator) -> tuple[list, list[bool]]:
    """Contours of every kind the checks tell apart, many of each, shuffled."""
    square = np.array([[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]])
    kinds = [
        lambda: square * rng.uniform(0.1, 10) + rng.uniform(-1e3, 1e3, 2),  # ordinary, counter-clockwise
        lambda: (square * rng.uniform(0.1, 10))[::-1].copy(),  # clockwise
        lambda: rng.normal(size=(rng.integers(3, 40), 2)),  # random polygons
        lambda: np.vstack([square, square[:1]]),  # first point repeated at the end
        lambda: np.vstack([square[:2], square[1:]]),  # a repeated point
        lambda: np.column_stack([np.arange(5.0), 2 * np.arange(5.0)]),  # collinear
        lambda: np.column_stack([np.arange(5.0), 2 * np.arange(5.0) + [0, 0, 1e-12, 0, 0]]),  # nearly collinear
        lambda: np.array([[0.0, 0.0], [1.0, np.nan], [1.0, 1.0]]),  # not finite
        lambda: np.zeros((4, 2)),  # one point
        lambda: square * 1e-303,  # too small
        lambda: square * 1e303,  # too large
        lambda: square[:2].copy(),  # too few points
        lambda: square + 1e12,  # far off
    ]
    items, closed = [], []
    for _ in range(400):
        k = int(rng.integers(len(kinds)))
        items.append(kinds[k]())
        closed.append(bool(rng.random() < 0.8))
    return items, closed


def test_as_contours_gives_what_as_contour_gives_for_every_kind_of_contour():
    items, closed = _zoo(np.random.default_rng(7))
    names = [f"c{k}" for k in range(len(items))]
    batch = as_contours(items, closed, names=names)
    kinds = set()
    for item, is_closed, name, got in zip(items, closed, names, batch):
        try:
            want = as_contour(item, closed=is_closed, orient=False, name=name)
        except InvalidShapeError as exc:
            assert isinstance(got, InvalidShapeError) and str(got) == str(exc)
            kinds.add("error")
            continue
        assert isinstance(got, Contour) and got.closed == want.closed
        np.testing.assert_array_equal(got.points, want.points)
        np.testing.assert_array_equal(got.input_index, want.input_index)
        assert not got.points.flags.writeable
        kinds.add("ok")
    assert kinds == {"ok", "error"}


def test_orientations_agree_with_orientation():
    rng = np.random.default_rng(3)
    contours = [rng.normal(size=(int(rng.integers(3, 30)), 2)) * 10.0 ** rng.uniform(-5, 5) for _ in range(300)]
    contours.append(np.array([[0.0, 0.0], [1.0, 1.0], [2.0, 2.0]]))  # flat
    contours.append(np.array([[0.0, 0.0], [2.0, 0.0], [1.0, 1e-10]]) + 1e9)  # nearly flat, far off
    np.testing.assert_array_equal(orientations(contours), [orientation(c) for c in contours])


def test_reading_an_svg_of_many_elements_costs_no_per_contour_checks(tmp_path, monkeypatch):
    """The work per element is bounded: the one-contour checks run a fixed number of times, not per element."""
    import shapemorph

    n = 3000
    rects = "".join(f'<rect x="{k % 100 * 3}" y="{k // 100 * 3}" width="2" height="2"/>' for k in range(n))
    path = tmp_path / "many.svg"
    path.write_text(f'<svg xmlns="http://www.w3.org/2000/svg" width="300" height="300">{rects}</svg>')
    calls = {"as_contour": 0, "orientation": 0, "_unit_area": 0}
    for name in calls:
        real = getattr(contour_module, name)

        def counted(*args, _real=real, _name=name, **kwargs):
            calls[_name] += not isinstance(args[0], Contour)  # a Contour is returned as it is
            return _real(*args, **kwargs)

        monkeypatch.setattr(contour_module, name, counted)
    shape = shapemorph.read(path)
    assert shape.n_contours == n and all(len(c) == 4 for c in shape.contours)
    assert max(calls.values()) <= 10, calls  # was one or two of each per element
