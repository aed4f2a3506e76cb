"""Occlusion fields on meshes: exact, mesh-adaptive, the PyVista accessor, exports."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz import config
from lightbuffer_viz.fields import export_field, occlusion_field

SCENE = Path(__file__).resolve().parent.parent / "data" / "scenes" / "sphere_on_plane.toml"


@pytest.fixture(scope="module")
def scene():
    return lb.load_scene(SCENE)


@pytest.fixture(scope="module")
def ground():
    import pyvista as pv

    return pv.Plane(i_size=8, j_size=8, i_resolution=120, j_resolution=120)


def test_field_is_the_engines_occlusion_at_the_offset_vertices(scene, ground):
    field = occlusion_field(ground, scene)
    diag = float(np.linalg.norm(np.ptp(np.asarray(ground.points), axis=0)))  # the mesh's own size
    pts = np.asarray(ground.points) + config.RECEIVER_OFFSET * diag * np.asarray(field.point_data["Normals"])
    ref = lb.occlusion(scene, pts, method="reference")
    assert np.mean(field.point_data["occlusion"] == ref) > 0.999
    assert np.array_equal(field.point_data["state"], lb.occlusion_state(field.point_data["occlusion"]))
    assert field.field_data["lb_resolution"][0] == 64 and field.field_data["light_0_name"][0] == "key"


def test_adaptive_field_computes_few_vertices_and_matches_the_exact_one(scene, ground):
    exact = occlusion_field(ground, scene)
    adaptive = occlusion_field(ground, scene, adaptive=True, compare=True)
    n_exact = int(adaptive.field_data["light_0_exact_vertices"][0])
    assert n_exact == int(adaptive.point_data["exact_0"].sum()) and n_exact < 0.35 * adaptive.n_points
    diff = np.abs(adaptive.point_data["occlusion_0"] - exact.point_data["occlusion_0"])
    assert np.mean(adaptive.point_data["state_0"] != exact.point_data["state_0"]) < 0.001
    assert diff.max() == pytest.approx(adaptive.field_data["light_0_max_error"][0])
    assert np.all(diff[adaptive.point_data["exact_0"] == 1] == 0)  # exact where it says so


@pytest.mark.parametrize("suffix", [".vtp", ".npz", ".csv"])
def test_exports_round_trip(scene, ground, tmp_path, suffix):
    import pyvista as pv

    field = occlusion_field(ground, scene)
    path = tmp_path / f"f{suffix}"
    export_field(field, path)
    occ = np.asarray(field.point_data["occlusion_0"])
    if suffix == ".vtp":
        back = pv.read(path)
        assert np.array_equal(back.point_data["occlusion_0"], occ)
        assert np.array_equal(back.point_data["state_0"], field.point_data["state_0"])
    elif suffix == ".npz":
        data = np.load(path)
        assert np.array_equal(data["occlusion_0"], occ) and np.array_equal(data["points"], field.points)
    else:
        data = np.genfromtxt(path, delimiter=",", names=True)
        assert {"x", "y", "z", "occlusion_0", "state_0"} <= set(data.dtype.names)
        np.testing.assert_allclose(data["occlusion_0"], occ, rtol=1e-9, atol=1e-12)


def test_accessor_is_registered_by_entry_point_without_importing_the_package():
    code = ("import pyvista as pv, sys\n"
            "assert 'lightbuffer_viz' not in sys.modules\n"
            "from lightbuffer_viz.scene.loader import load_scene\n"
            f"scene = load_scene({str(SCENE)!r})\n"
            "f = pv.Plane(i_size=8, j_size=8, i_resolution=20, j_resolution=20).lightbuffer.occlusion(scene)\n"
            "print(sorted(k for k in f.point_data.keys() if k.startswith(('occ', 'state'))))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert "['occlusion', 'occlusion_0', 'state', 'state_0']" in out.stdout


@pytest.mark.parametrize("path", sorted((Path(__file__).resolve().parent.parent / "data").glob("*/*.toml")),
                         ids=lambda p: p.stem)
def test_receiver_count_equals_the_subdivided_receivers(path):
    """Progress bars count receivers without subdividing: the count equals what subdivision makes."""
    from lightbuffer_viz.fields import receiver_count, receiver_meshes

    scene = lb.load_scene(path)
    b = scene.bounds(with_lights=False)
    for max_edge in (None, float(np.linalg.norm(b[1] - b[0])) / 60):
        assert receiver_count(scene, max_edge) == sum(m.n_vertices for _, m in receiver_meshes(scene, max_edge))
