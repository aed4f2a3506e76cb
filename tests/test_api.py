"""Bad input to the Python API: one clear SceneError, never a Numba traceback."""

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.scene.primitives import plane


@pytest.fixture
def scene():
    return lb.Scene([plane(center=(0, 0, 1), size=(2, 2))], [lb.AreaLight.disk((0, 0, 5), (0, 0, 0), 0.5, 8)])


@pytest.mark.parametrize("points, match", [
    ([[0, 0, np.nan]], "points: 1 value"),
    ([[0, 0, np.inf], [1, 1, 1]], "NaN or infinite"),
    ([[0, 0]], r"points: expected shape \(N, 3\)"),
    ([0.0, 0.0, 0.0], r"points: expected shape \(N, 3\)"),
    ([["a", "b", "c"]], "points"),
])
def test_bad_points(scene, points, match):
    for method in ("lightbuffer", "reference"):
        with pytest.raises(lb.SceneError, match=match):
            lb.occlusion(scene, points, method=method)


@pytest.mark.parametrize("kwargs, match", [
    (dict(method="raytrace"), "method: must be one of 'clusters', 'lightbuffer', 'reference'"),
    (dict(lb_resolution=0), "lb_resolution: must be from 1 to 256"),
    (dict(lb_resolution=257), "lb_resolution: must be from 1 to 256"),
    (dict(light=3), "light: light index must be 0..0"),
    (dict(light="sun"), "no light named 'sun'"),
])
def test_bad_settings(scene, kwargs, match):
    with pytest.raises(lb.SceneError, match=match):
        lb.occlusion(scene, [[0, 0, 0]], **kwargs)


@pytest.mark.parametrize("build, match", [
    (lambda: lb.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, np.nan]], [[0, 1, 2]]), "vertices: 1 value"),
    (lambda: lb.Mesh([[0, 0, 0], [1, 0, 0]], [[0, 1, 2]]), r"faces: 1 index\(es\) out of range; allowed 0..1"),
    (lambda: lb.Mesh([[0, 0, 0, 1]], [[0, 0, 0]]), r"vertices: expected shape \(N, 3\)"),
    (lambda: lb.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1]]), r"faces: expected shape \(F, 3\)"),
    (lambda: lb.Mesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 1.5]]), "face indices must be integers"),
    (lambda: lb.AreaLight.disk((0, 0, 5), (0, 0, 0), 0.5, luxels=65), "luxels: must be from 1 to 64"),
    (lambda: lb.AreaLight.disk((0, 0, 5), (0, 0, 0), 0.5, luxels=0), "luxels: must be from 1 to 64"),
    (lambda: lb.AreaLight.disk((0, 0, 5), (0, 0, 5), 0.5), "aim: must differ from the light's center"),
    (lambda: lb.AreaLight.disk((0, 0, 5), (0, 0, 0), 0.5, pattern="sobol"), "pattern: must be one of grid"),
    (lambda: lb.AreaLight.rectangle((0, 0, 5), (0, 0, 0), 1, 1, intensity=np.ones((3, 3))),
     r"intensity: expected shape \(16, 16\)"),
    (lambda: lb.Scene([], []), "meshes: the scene has no triangles"),
    (lambda: lb.Scene([plane(size=(2, 2))], [lb.AreaLight.disk((0, 0, 5), (0, 0, 9), 0.5)]),
     "faces away from the scene"),
])
def test_bad_arrays(build, match):
    with pytest.raises(lb.SceneError, match=match):
        build()


def test_g64_rows_use_all_64_bits():
    """A 64 x 64 light: the last column (bit 63) is hidden and seen like every other."""
    light = lb.AreaLight.rectangle((0, 0, 10), (0, 0, 0), 2.0, 2.0, luxels=64)
    x = light.luxel_positions()[:, 0]
    edge = 0.5 * (np.sort(np.unique(x))[-1] + np.sort(np.unique(x))[-2])  # between the two last columns
    # a half-plane at z = 5 whose shadow (seen from the origin) hides only the column at the largest x
    occl = lb.Mesh([[edge / 2, -50, 5], [edge / 2, 50, 5], [50, 0, 5]], [[0, 1, 2]])
    scene = lb.Scene([occl], [light])
    vis = lb.visible_luxels(scene, [[0, 0, 0]])[0]
    ref = lb.visible_luxels(scene, [[0, 0, 0]], method="reference")[0]
    assert np.array_equal(vis, ref)
    assert np.array_equal(~vis, x > edge) and (~vis).sum() == 64
