"""The tests' own geometry (tests/naive.py) against dense sampling and constructed ties."""

import numpy as np

from tests.naive import point_triangle_distance, segment_segment_distance, tie_pairs


def test_segment_distance_matches_dense_sampling():
    rng = np.random.default_rng(0)
    p0, p1, q0, q1 = (rng.normal(size=(200, 3)) for _ in range(4))
    t = np.linspace(0, 1, 401)
    a = p0[:, None] + t[None, :, None] * (p1 - p0)[:, None]
    b = q0[:, None] + t[None, :, None] * (q1 - q0)[:, None]
    dense = np.linalg.norm(a[:, :, None] - b[:, None, :], axis=-1).min(axis=(1, 2))
    exact = segment_segment_distance(p0, p1, q0, q1)
    assert np.all(exact <= dense + 1e-12) and np.all(dense - exact < 5e-3)


def test_point_triangle_distance_inside_and_outside():
    tri = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0.0]])
    assert point_triangle_distance(np.array([0.2, 0.2, 0.5]), tri) == 0.5
    assert np.isclose(point_triangle_distance(np.array([2.0, 0, 0]), tri), 1.0)
    assert np.isclose(point_triangle_distance(np.array([-1.0, -1.0, 0]), tri), np.sqrt(2))


def test_tie_pairs_flags_a_segment_through_an_edge_and_not_a_clear_one():
    tris = np.array([[[0, 0, 1], [1, 0, 1], [0, 1, 1.0]]])
    points = np.array([[0.5, 0.0, 0.0], [0.25, 0.25, 0.0]])   # below the edge y = 0; below the interior
    luxels = np.array([[0.5, 0.0, 2.0], [0.25, 0.25, 2.0]])
    ties = tie_pairs(points, luxels, tris, np.array([0, 1]), np.array([0, 1]), 1e-9)
    assert ties.tolist() == [True, False]
