"""Bicubic B-spline patches: evaluation, subdivision to a tolerance without cracks, exact normals downstream."""

import tomllib
from pathlib import Path

import numpy as np
import pytest

import lightbuffer_viz as lb
from lightbuffer_viz.engine.bspline import evaluate_points
from lightbuffer_viz.errors import SceneError
from lightbuffer_viz.scene.mesh import subdivide
from lightbuffer_viz.scene.patches import DEFAULT_TOLERANCE, net_size, patch_mesh, patch_normals, tessellate

DATA = Path(__file__).resolve().parents[1] / "data"
PAPER = DATA / "scenes" / "paper_like.toml"


def shipped_net(name):
    return np.array(tomllib.loads((DATA / "scenes" / "patches" / f"{name}.toml").read_text())["control_points"])


def wavy_net(m=6, n=5, seed=0):
    """A bumpy net with random heights (curvature varies from span to span)."""
    rng = np.random.default_rng(seed)
    x, y = np.meshgrid(np.linspace(-1, 1, m), np.linspace(-0.8, 0.8, n), indexing="ij")
    return np.stack([x, y, 0.4 * rng.standard_normal((m, n))], -1)


NETS = {"dome": lambda: shipped_net("dome"), "saddle": lambda: shipped_net("saddle"),
        "arch": lambda: shipped_net("arch"), "wavy": wavy_net}


def sample_weights():
    """Barycentric weights: centroid, edge midpoints, corners, and some random interior points."""
    fixed = [(1 / 3, 1 / 3, 1 / 3), (0.5, 0.5, 0), (0, 0.5, 0.5), (0.5, 0, 0.5), (1, 0, 0), (0, 1, 0), (0, 0, 1)]
    rng = np.random.default_rng(7)
    return np.vstack([np.array(fixed), rng.dirichlet([1, 1, 1], 12)])


def parametric_error(net, t):
    """Largest |S(u, v) - T(u, v)| over the sample points of every triangle (T: the flat triangle)."""
    uv, pos = t.uv[t.faces], t.vertices[t.faces]
    worst = 0.0
    for w in sample_weights():
        s = evaluate_points(net, np.einsum("k,fkc->fc", w, uv))[0]
        worst = max(worst, float(np.linalg.norm(s - np.einsum("k,fkc->fc", w, pos), axis=1).max()))
    return worst


# ------------------------------------------------------------------ evaluation
def test_uniform_bspline_reproduces_a_plane_and_a_bilinear_saddle_exactly():
    # linear control values (with the phantom points beyond the ends) give a linear function
    s = np.arange(-1, 5) / 3.0  # 6 points, 3 spans: s(u) = u
    x, y = np.meshgrid(s, s[:5], indexing="ij")
    net = np.stack([x, 2 * y, x * y], -1)
    uv = np.random.default_rng(1).random((50, 2))
    p = evaluate_points(net, uv)[0]
    np.testing.assert_allclose(p[:, 0], uv[:, 0], atol=1e-14)
    np.testing.assert_allclose(p[:, 1], 2 * uv[:, 1] * 2 / 3, atol=1e-14)  # 5 points, 2 spans: s(v) = 2v/3
    np.testing.assert_allclose(p[:, 2], p[:, 0] * p[:, 1] / 2, atol=1e-14)


@pytest.mark.parametrize("name", list(NETS))
def test_normals_and_tangents_agree_with_finite_differences_of_the_position(name):
    net = NETS[name]()
    rng = np.random.default_rng(3)
    uv = 0.02 + 0.96 * rng.random((200, 2))
    pos, du, dv, normal = evaluate_points(net, uv)
    h = 1e-6
    fd_u = (evaluate_points(net, uv + [h, 0])[0] - evaluate_points(net, uv - [h, 0])[0]) / (2 * h)
    fd_v = (evaluate_points(net, uv + [0, h])[0] - evaluate_points(net, uv - [0, h])[0]) / (2 * h)
    scale = net_size(net)
    np.testing.assert_allclose(du, fd_u, atol=1e-6 * scale)
    np.testing.assert_allclose(dv, fd_v, atol=1e-6 * scale)
    fd_n = np.cross(fd_u, fd_v)
    fd_n /= np.linalg.norm(fd_n, axis=1, keepdims=True)
    np.testing.assert_allclose(normal, fd_n, atol=1e-6)
    np.testing.assert_allclose(np.linalg.norm(normal, axis=1), 1.0, atol=1e-12)


# ------------------------------------------------------------------ subdivision
@pytest.mark.parametrize("tolerance", [0.03, DEFAULT_TOLERANCE, 0.003])
@pytest.mark.parametrize("name", list(NETS))
def test_subdivision_error_is_below_the_tolerance(name, tolerance):
    net = NETS[name]()
    t = tessellate(net, tolerance)
    assert t.tolerance == pytest.approx(tolerance * net_size(net))
    err = parametric_error(net, t)
    assert err <= t.tolerance
    # and the vertices lie on the surface, with its exact normals
    p, _, _, n = evaluate_points(net, t.uv)
    np.testing.assert_allclose(t.vertices, p, atol=1e-14 * net_size(net))
    np.testing.assert_allclose(t.normals, n, atol=1e-14)


def edge_counts(vertices, faces, scale):
    """Undirected edges of the mesh welded by position (to 1e-9 of ``scale``) and how many faces use each."""
    key = np.round(vertices / (1e-9 * scale)).astype(np.int64)
    _, weld = np.unique(key, axis=0, return_inverse=True)
    f = weld.reshape(-1)[faces]
    assert np.all((f[:, 0] != f[:, 1]) & (f[:, 1] != f[:, 2]) & (f[:, 2] != f[:, 0]))  # no collapsed triangle
    e = np.sort(np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]]), axis=1)
    edges, counts = np.unique(e, axis=0, return_counts=True)
    return edges, counts, weld


@pytest.mark.parametrize("tolerance", [0.05, DEFAULT_TOLERANCE, 0.002])
@pytest.mark.parametrize("name", list(NETS))
def test_no_cracks_every_interior_edge_has_two_triangles(name, tolerance):
    net = NETS[name]()
    t = tessellate(net, tolerance)
    edges, counts, weld = edge_counts(t.vertices, t.faces, net_size(net))
    assert set(np.unique(counts)) <= {1, 2}
    # an edge used once lies on the border of the (u, v) square (no T-junction, no hole inside)
    uv = np.empty((weld.max() + 1, 2))
    uv[weld.reshape(-1)] = t.uv
    a, b = uv[edges[counts == 1, 0]], uv[edges[counts == 1, 1]]
    on_border = np.zeros(len(a), bool)
    for c in (0, 1):
        for side in (0.0, 1.0):
            on_border |= (a[:, c] == side) & (b[:, c] == side)
    assert on_border.all()
    # the border is covered once: its edges' (u, v) lengths add up to the perimeter 4
    assert np.abs(a - b).sum() == pytest.approx(4.0)
    # consistent orientation: every interior edge is traversed once in each direction
    f = weld.reshape(-1)[t.faces]
    directed = np.concatenate([f[:, [0, 1]], f[:, [1, 2]], f[:, [2, 0]]])
    assert len(np.unique(directed, axis=0)) == len(directed)
    # the triangles cover the (u, v) square exactly once
    uvf = t.uv[t.faces]
    d1, d2 = uvf[:, 1] - uvf[:, 0], uvf[:, 2] - uvf[:, 0]
    area = 0.5 * (d1[:, 0] * d2[:, 1] - d1[:, 1] * d2[:, 0])
    assert np.all(area > 0) and area.sum() == pytest.approx(1.0)


def test_neighbouring_leaves_differ_by_at_most_one_level_and_curved_parts_are_finer():
    net = wavy_net(8, 8, seed=2)
    t = tessellate(net, 0.002)
    depth = np.zeros((5 << 8, 5 << 8), int)
    fine = 8
    for d, i, j in t.leaves:
        s = 1 << (fine - d)
        depth[i * s:(i + 1) * s, j * s:(j + 1) * s] = d
    assert np.abs(np.diff(depth, axis=0)).max() <= 1 and np.abs(np.diff(depth, axis=1)).max() <= 1
    assert depth.max() > depth.min()  # adaptive: not one uniform level
    # a flat patch needs no subdivision: two triangles per span
    flat = net.copy()
    flat[..., 2] = 0.3 * flat[..., 0] - 0.2 * flat[..., 1]
    assert len(tessellate(flat, 0.002).faces) == 2 * 5 * 5


@pytest.mark.parametrize("name", list(NETS))
def test_triangle_count_falls_as_the_tolerance_grows(name):
    net = NETS[name]()
    tolerances = [0.001, 0.003, 0.01, 0.03, 0.1]
    counts = [len(tessellate(net, tol).faces) for tol in tolerances]
    assert all(a >= b for a, b in zip(counts, counts[1:])), counts
    assert counts[0] > counts[-1], counts


def test_paper_like_scene_has_about_1200_patch_triangles():
    scene = lb.load_scene(PAPER)
    patches = [m for m in scene.meshes if m.has_patches]
    assert [m.name for m in patches] == ["dome", "saddle", "arch"]
    assert 1000 <= sum(m.n_faces for m in patches) <= 1500
    for m in patches:  # placed in the scene: still no cracks, within the tolerance, exact normals
        net = m.patch_nets[0]
        edges, counts, _ = edge_counts(m.vertices, m.faces, scene.size)
        assert set(np.unique(counts)) <= {1, 2}
        p, _, _, n = evaluate_points(net, m.uv)
        np.testing.assert_allclose(m.vertices, p, atol=1e-12)
        np.testing.assert_allclose(m.vertex_normals(), n, atol=1e-12)
        t = tessellate(net, DEFAULT_TOLERANCE)
        assert len(t.faces) == m.n_faces
        assert parametric_error(net, t) <= t.tolerance
        # faces are oriented along S_u x S_v: every face normal agrees with the exact normals at its corners
        fn = m.face_normals()
        assert np.all(np.einsum("fc,fkc->fk", fn, n[m.faces]) > 0.5)


# ------------------------------------------------------------------ the mesh carries (u, v)
def test_transformed_mesh_keeps_exact_normals_even_when_mirrored():
    mesh = patch_mesh(shipped_net("dome"), 0.02, name="dome")
    for scale in (2.0, (1.0, -1.0, 1.0), (-0.5, 2.0, 1.5)):
        m = mesh.transformed(scale=scale, rotate_deg=(10, 20, 30), translate=(1, 2, 3))
        p, _, _, n = evaluate_points(m.patch_nets[0], m.uv)
        np.testing.assert_allclose(m.vertices, p, atol=1e-12)
        np.testing.assert_allclose(m.vertex_normals(), n, atol=1e-12)
        assert np.all(np.einsum("fc,fkc->fk", m.face_normals(), n[m.faces]) > 0.5)


def test_subdivide_keeps_uv_patch_ids_and_exact_normals():
    mesh = patch_mesh(wavy_net(), 0.02, name="wavy")
    fine = subdivide(mesh, 2)
    assert fine.has_patches and fine.n_faces == 16 * mesh.n_faces and np.all(fine.patch == 0)
    # the old vertices keep their (u, v); every vertex gets the exact normal at its (u, v)
    np.testing.assert_array_equal(fine.uv[:mesh.n_vertices], mesh.uv)
    np.testing.assert_allclose(fine.vertex_normals(), patch_normals(fine, fine.uv, np.zeros(fine.n_vertices, int)),
                               atol=1e-12)
    # the surface is unchanged: a new vertex is the mean of its edge's ends, in position and in (u, v),
    # so positions stay the same affine function of (u, v) on each coarse triangle
    f = mesh.faces[0]
    a = np.column_stack([mesh.uv[f], np.ones(3)])
    coef = np.linalg.solve(a, mesh.vertices[f])  # position = [u, v, 1] @ coef on face 0
    kids = fine.faces[[0, mesh.n_faces, 2 * mesh.n_faces, 3 * mesh.n_faces]]  # face 0's children, level 1...
    v = np.unique(kids)
    inside = v[np.all(np.linalg.solve(a.T, np.column_stack([fine.uv[v], np.ones(len(v))]).T) > -1e-12, axis=0)]
    np.testing.assert_allclose(fine.vertices[inside], np.column_stack([fine.uv[inside], np.ones(len(inside))]) @ coef,
                               atol=1e-12)


def test_mesh_refuses_inconsistent_patch_data():
    mesh = patch_mesh(wavy_net(), 0.05)
    with pytest.raises(SceneError, match="give all three or none"):
        lb.Mesh(mesh.vertices, mesh.faces, uv=mesh.uv)
    with pytest.raises(SceneError, match="patch ids must be"):
        lb.Mesh(mesh.vertices, mesh.faces, uv=mesh.uv, patch=mesh.patch + 1, patch_nets=mesh.patch_nets)
    with pytest.raises(SceneError, match=r"uv: expected shape"):
        lb.Mesh(mesh.vertices, mesh.faces, uv=mesh.uv[:-1], patch=mesh.patch, patch_nets=mesh.patch_nets)


# ------------------------------------------------------------------ scene files
PLANE = '[[meshes]]\nprimitive = "plane"\nsize = [4.0, 4.0]\n'


def test_inline_control_points_and_patch_files_load(tmp_path):
    net = wavy_net(4, 5)
    rows = str(net.tolist())
    (tmp_path / "p.toml").write_text(f"control_points = {rows}\ntolerance = 0.02\n")
    (tmp_path / "s.toml").write_text(
        PLANE + f'[[meshes]]\nname = "inline"\ncontrol_points = {rows}\ntolerance = 0.005\ntranslate = [0, 0, 1]\n'
        '[[meshes]]\nname = "file"\npatch = "p.toml"\ntranslate = [0, 0, 1]\n'
        '[[meshes]]\nname = "override"\npatch = "p.toml"\ntolerance = 0.005\ntranslate = [0, 0, 1]\n')
    s = lb.load_scene(tmp_path / "s.toml")
    inline, from_file, override = s.meshes[1:]
    assert inline.n_faces == len(tessellate(net, 0.005).faces) == override.n_faces
    assert from_file.n_faces == len(tessellate(net, 0.02).faces) < inline.n_faces
    np.testing.assert_allclose(inline.patch_nets[0], net + [0, 0, 1])


@pytest.mark.parametrize("mesh, field, allowed", [
    ('control_points = [[[0, 0, 0]]]', "meshes[1].control_points", "4..256 rows of 4..256 points"),
    ('control_points = "x"', "meshes[1].control_points", "expected numbers"),
    ('patch = "missing.toml"', "meshes[1].patch", "patch file not found"),
    ('patch = "p.toml"\ntolerance = 0', "meshes[1].tolerance", "must be from 1e-05 to 1"),
    ('patch = "bad.toml"', "bad.toml: colour", "unknown key"),
    ('patch = "p.toml"\nsize = [1, 1]', "meshes[1].size", "unknown key"),
    ('patch = "p.toml"\nprimitive = "plane"', "meshes[1]", "needs exactly one of"),
])
def test_bad_patches_name_file_field_and_allowed(tmp_path, mesh, field, allowed):
    net = wavy_net(4, 4).tolist()
    (tmp_path / "p.toml").write_text(f"control_points = {net}\n")
    (tmp_path / "bad.toml").write_text(f"control_points = {net}\ncolour = 1\n")
    (tmp_path / "s.toml").write_text(PLANE + "[[meshes]]\n" + mesh + "\n")
    with pytest.raises(SceneError, match=field.replace("[", r"\[").replace("]", r"\]") + ".*" + allowed):
        lb.load_scene(tmp_path / "s.toml")


# ------------------------------------------------------------------ renderer and fields
def test_renderer_shades_patches_with_the_exact_normal_at_the_pixels_uv():
    import dataclasses

    from lightbuffer_viz.engine.depth_buffer import render_depth_buffer
    from lightbuffer_viz.render import patch_normals as pixel_normals

    scene = lb.load_scene(PAPER)
    cam = dataclasses.replace(scene.camera, width=64, height=64)
    tris = np.concatenate([m.triangles() for m in scene.meshes])
    vnorm = np.concatenate([m.vertex_normals()[m.faces] for m in scene.meshes])
    surf = np.concatenate([np.full(m.n_faces, i, np.int32) for i, m in enumerate(scene.meshes)])
    db = render_depth_buffer(np.asarray(cam.eye, float), np.asarray(cam.look_at, float), np.asarray(cam.up, float),
                             cam.fov, cam.width, cam.height, tris, vnorm, surf)
    normal, label = pixel_normals(scene, db)
    assert np.array_equal(label, surf)  # one patch per mesh: the labels are the mesh indices
    first = np.concatenate([[0], np.cumsum([m.n_faces for m in scene.meshes])])
    checked = 0
    for k, m in enumerate(scene.meshes):
        sel = db.surface == k
        if not sel.any():
            continue
        if not m.has_patches:
            np.testing.assert_array_equal(normal[sel], db.normal[sel])
            continue
        local = db.tri[sel] - first[k]
        b = db.bary[sel]
        w = np.stack([1 - b[:, 0] - b[:, 1], b[:, 0], b[:, 1]], 1)
        uv = np.einsum("nk,nkc->nc", w, m.uv[m.faces[local]])
        np.testing.assert_allclose(normal[sel], evaluate_points(m.patch_nets[0], uv)[3], atol=1e-12)
        checked += int(sel.sum())
    assert checked > 500


def test_fields_get_exact_normals_on_patch_receivers():
    from lightbuffer_viz.fields import receiver_meshes

    scene = lb.load_scene(PAPER)
    for k, m in receiver_meshes(scene, max_edge=scene.size / 300):
        if m.has_patches:
            n = evaluate_points(m.patch_nets[0], m.uv)[3]
            np.testing.assert_allclose(m.vertex_normals(), n, atol=1e-12)


# ------------------------------------------------------------------ views
def test_wireframe_and_anaglyph_views_render_off_screen(tmp_path):
    import imageio.v3 as iio

    from lightbuffer_viz.viz.common import save_screenshot
    from lightbuffer_viz.viz.wireframe import anaglyph_wireframe, subdivision_wireframe

    scene = lb.load_scene(PAPER)
    p = subdivision_wireframe(scene, window_size=(320, 240), control_nets=True)
    save_screenshot(p, tmp_path / "wire.png")
    img = iio.imread(tmp_path / "wire.png")
    assert img.shape[:2] == (240, 320) and (img[..., :3] < 200).any()
    p = anaglyph_wireframe(scene, window_size=(320, 240))
    assert p.ren_win.GetStereoRender() and p.ren_win.GetStereoTypeAsString() == "Anaglyph"
    save_screenshot(p, tmp_path / "anaglyph.png")
    rgb = iio.imread(tmp_path / "anaglyph.png")[..., :3].astype(int)
    red = (rgb[..., 0] > 150) & (rgb[..., 1] < 100)      # seen by the left eye only
    cyan = (rgb[..., 0] < 100) & (rgb[..., 2] > 150)     # seen by the right eye only
    assert red.sum() > 50 and cyan.sum() > 50
