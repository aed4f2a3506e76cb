"""Occlusion fields on the vertices of a scene's receiving meshes.

Receivers are the vertices of every mesh with ``receives_shadows``, offset
along their vertex normal by ``offset`` (default: each mesh's own,
``config.RECEIVER_OFFSET`` = 1e-4 of that mesh's diagonal, see
:func:`.scene.scene.receiver_offset`) so that a surface does not shadow
itself through rounding; point array ``receiver_offset`` records it, and
:func:`receiver_points` gives the points evaluated.  The side that is shaded is the
side the normals point to (outward for closed primitives, "up" for the
sheets of the shipped scenes).

The result is a :class:`pyvista.PolyData` (all receivers merged) with point
arrays ``occlusion_<k>`` (float64) and ``state_<k>`` (int8: 0 lit,
1 penumbra, 2 umbra) per light ``k``, plus ``occlusion`` / ``state`` when
the scene has one light; cell array ``mesh_id``; field data recording the
settings and timings.
"""

import time

import numpy as np

from . import config, memory
from .api import ShadowSetup, occlusion_state
from .scene.mesh import levels_for_edge, subdivide, subdivided_counts
from .scene.scene import receiver_offset


def receiver_meshes(scene, max_edge=None):
    """The scene's receiving meshes, subdivided so no edge is longer than ``max_edge`` (if given)."""
    out = []
    for k in scene.receivers():
        m = scene.meshes[k]
        if max_edge is not None and m.n_faces:
            m = subdivide(m, levels_for_edge(m, max_edge))
        out.append((k, m))
    return out


def receiver_count(scene, max_edge=None):
    """Number of receiver vertices :func:`receiver_meshes` gives, counted without subdividing (progress bars)."""
    return sum(subdivided_counts(m, levels_for_edge(m, max_edge) if max_edge is not None and m.n_faces else 0)[0]
               for m in (scene.meshes[k] for k in scene.receivers()))


def require_memory(scene, max_edge):
    """Refuse (:class:`.errors.EngineError`) a field whose vertices at ``max_edge`` would not fit in memory."""
    n_vert = receiver_count(scene, max_edge)
    memory.require(n_vert * memory.BYTES_PER_FIELD_VERTEX + scene.n_triangles * memory.BYTES_PER_TRIANGLE,
                   f"a field of {n_vert:,} receiver vertices"
                   + (f" (edges of at most {max_edge:g})" if max_edge else ""),
                   "raise the largest edge (max_edge, lbviz field --max-edge) or use coarser receivers")


def scene_field(scene, lb_resolution=config.DEFAULT_LB_RESOLUTION, max_edge=None, offset=None,
                progress=None, adaptive=False, compare=False):
    """Occlusion of every light at every receiver vertex, as a PyVista PolyData.

    Parameters
    ----------
    scene : Scene
    lb_resolution : int
        ``B`` of each light buffer.
    max_edge : float, optional
        Subdivide receivers until no edge is longer (scene units); None keeps them.
    offset : float, optional
        Normal offset of the receiver points (scene units); default each
        receiving mesh's own (:func:`.scene.scene.receiver_offset`).
    progress : callable, optional
        ``progress(k)`` after each chunk of ``k`` point evaluations.
    adaptive, compare : bool
        As for :func:`occlusion_field`.

    Returns
    -------
    pyvista.PolyData
        The field (see :func:`occlusion_field`), with cell array ``mesh_id``.
    timings : dict
        ``light_<k>_build_s``, ``light_<k>_occlusion_s`` (and ``light_<k>_mean_candidates`` when not adaptive).
    """
    import pyvista as pv

    from .errors import SceneError

    require_memory(scene, max_edge)
    parts = receiver_meshes(scene, max_edge)
    if not parts:
        raise SceneError(scene.source, "meshes", "no mesh receives shadows (receives_shadows = false on all): "
                         "a field needs at least one receiving mesh")
    verts, faces, normals, mesh_id, base = [], [], [], [], 0
    for k, m in parts:
        verts.append(m.vertices)
        normals.append(m.vertex_normals())
        faces.append(m.faces + base)
        mesh_id.append(np.full(m.n_faces, k, np.int32))
        base += m.n_vertices
    v, f, n = np.vstack(verts), np.vstack(faces), np.vstack(normals)
    pd = pv.PolyData(v, np.hstack([np.full((len(f), 1), 3), f]).ravel())
    pd.point_data["Normals"] = n
    if offset is None:  # each receiving mesh's own (a far, unrelated mesh changes nothing)
        own = scene.receiver_offsets()
        offset = np.concatenate([np.full(m.n_vertices, own[k]) for k, m in parts])
    field = occlusion_field(pd, scene, lb_resolution, offset, adaptive=adaptive, compare=compare, progress=progress)
    field.cell_data["mesh_id"] = np.concatenate(mesh_id)
    field.field_data["max_edge"] = [np.nan if max_edge is None else float(max_edge)]
    timings = {k: float(field.field_data[k][0]) for k in field.field_data.keys()
               if k.startswith("light_") and k.endswith(("_build_s", "_occlusion_s", "_mean_candidates"))}
    return field, timings


def vertex_areas(field):
    """(N,) float64: each vertex's share of the surface, a third of the area of every triangle around it
    (scene units squared; the weights of :func:`state_area_shares`)."""
    pts = np.asarray(field.points, np.float64)
    out = np.zeros(len(pts))
    if field.n_cells:
        f = np.asarray(field.regular_faces)
        area = 0.5 * np.linalg.norm(np.cross(pts[f[:, 1]] - pts[f[:, 0]], pts[f[:, 2]] - pts[f[:, 0]]), axis=1)
        for c in range(3):
            np.add.at(out, f[:, c], area / 3.0)
    return out


def state_area_shares(field, light=0):
    """(3,) float64: the shares of the field's surface *area* lit, in penumbra and in umbra for ``light``.

    Each vertex stands for a third of the triangles around it
    (:func:`vertex_areas`), so the shares do not depend on how finely a
    region happens to be subdivided, as counts of vertices would; they sum
    to 1 (zeros for a surface without area).
    """
    state = np.asarray(field.point_data[f"state_{light}"])
    w = vertex_areas(field)
    total = w.sum()
    if not total > 0:
        return np.zeros(3)
    return np.array([w[state == s].sum() / total for s in range(3)])


def receiver_points(field):
    """(N, 3) float64: the points a field was evaluated at, its vertices lifted along ``Normals`` by
    ``receiver_offset``."""
    return np.asarray(field.points) + np.asarray(field.point_data["receiver_offset"])[:, None] * \
        np.asarray(field.point_data["Normals"])


# ---------------------------------------------------------------- fields on any mesh
def _mesh_arrays(mesh):
    """(points (N, 3), faces (F, 3), normals (N, 3)) of an lb.Mesh or a triangulated PyVista surface."""
    from .scene.mesh import Mesh

    if isinstance(mesh, Mesh):
        return mesh.vertices, mesh.faces, mesh.vertex_normals()
    import pyvista as pv

    if not isinstance(mesh, pv.PolyData):
        mesh = mesh.extract_surface()
    tri = mesh if mesh.is_all_triangles else mesh.triangulate()
    if "Normals" in tri.point_data:
        normals = np.asarray(tri.point_data["Normals"], float)
    else:
        normals = np.asarray(tri.compute_normals(cell_normals=False, split_vertices=False,
                                                 auto_orient_normals=False).point_data["Normals"], float)
    faces = np.asarray(tri.regular_faces, np.int64) if tri.n_cells else np.zeros((0, 3), np.int64)
    return np.asarray(tri.points, float), faces, normals


def occlusion_field(mesh, scene, lb_resolution=config.DEFAULT_LB_RESOLUTION, offset=None, adaptive=False,
                    coarse_spacing=None, compare=False, progress=None):
    """Occlusion and state of every light of ``scene`` at the vertices of ``mesh``.

    Parameters
    ----------
    mesh : lightbuffer_viz.Mesh or pyvista.DataSet
        The receiving surface (triangulated if needed).  Its points are
        offset along their normals by ``offset`` (scene units: one number,
        or one per point; default :func:`.scene.scene.receiver_offset` of
        the mesh's own points) before evaluation.
    scene : Scene
        Supplies the lights and the shadow casters.
    lb_resolution : int
        ``B`` of each light buffer.
    adaptive : bool
        Mesh-space adaptive evaluation (:func:`adaptive_vertex_occlusion`):
        exact on a coarse subset and along every edge whose ends differ in
        state, interpolated elsewhere.
    coarse_spacing : float, optional
        Spacing of the coarse subset (default: the scene's mesh diagonal / 40).
    compare : bool
        With ``adaptive``, also compute the all-exact field and record the
        error (field data ``light_<k>_max_error``, ``..._rms_error``,
        ``..._state_differs``).

    Returns
    -------
    pyvista.PolyData
        Point arrays ``occlusion_<k>``, ``state_<k>`` (and ``occlusion`` /
        ``state`` for one light), ``exact_<k>`` (uint8, adaptive only: 1 where
        computed exactly); field data with the settings, timings and counts.

    Examples
    --------
    >>> import pyvista as pv, lightbuffer_viz as lb      # doctest: +SKIP
    >>> scene = lb.load_scene("data/scenes/sphere_on_plane.toml")  # doctest: +SKIP
    >>> ground = pv.Plane(i_size=10, j_size=10, i_resolution=100, j_resolution=100)  # doctest: +SKIP
    >>> field = ground.lightbuffer.occlusion(scene)       # doctest: +SKIP
    """
    import pyvista as pv

    pts, faces, normals = _mesh_arrays(mesh)
    lift = np.broadcast_to(np.asarray(receiver_offset(pts) if offset is None else offset, np.float64),
                           (len(pts),)).copy()  # per point, scene units
    points = pts + lift[:, None] * normals
    out = pv.PolyData(pts, np.hstack([np.full((len(faces), 1), 3), faces]).ravel() if len(faces) else None)
    out.point_data["Normals"] = normals
    if adaptive:
        edges = np.unique(np.sort(np.concatenate([faces[:, [0, 1]], faces[:, [1, 2]], faces[:, [2, 0]]]), axis=1),
                          axis=0) if len(faces) else np.zeros((0, 2), np.int64)
        b = scene.bounds(with_lights=False)
        spacing = coarse_spacing or float(np.linalg.norm(b[1] - b[0])) / 40
    for li, light in enumerate(scene.lights):
        t0 = time.perf_counter()
        setup = ShadowSetup(scene, li, lb_resolution)
        t1 = time.perf_counter()
        if adaptive:
            occ, exact = adaptive_vertex_occlusion(setup, points, edges, spacing, progress)
            out.point_data[f"exact_{li}"] = exact.astype(np.uint8)
            out.field_data[f"light_{li}_exact_vertices"] = [int(exact.sum())]
            if compare:
                full = setup.occlusion(points)
                err = np.abs(occ - full)
                out.field_data[f"light_{li}_max_error"] = [float(err.max()) if len(err) else 0.0]
                out.field_data[f"light_{li}_rms_error"] = [float(np.sqrt(np.mean(err ** 2))) if len(err) else 0.0]
                out.field_data[f"light_{li}_state_differs"] = [
                    float(np.mean(occlusion_state(occ) != occlusion_state(full))) if len(err) else 0.0]
        else:
            rows, stats = setup.rows(points, progress)
            occ = setup.occlusion_from_rows(rows)
            out.field_data[f"light_{li}_mean_candidates"] = [float(stats[:, 1].mean()) if len(stats) else 0.0]
        out.point_data[f"occlusion_{li}"] = occ
        out.point_data[f"state_{li}"] = occlusion_state(occ)
        out.field_data[f"light_{li}_build_s"] = [t1 - t0]
        out.field_data[f"light_{li}_occlusion_s"] = [time.perf_counter() - t1]
        out.field_data[f"light_{li}_name"] = [light.name]
        out.field_data[f"light_{li}_luxels"] = [light.n_luxels]
    if len(scene.lights) == 1:
        out.point_data["occlusion"] = out.point_data["occlusion_0"]
        out.point_data["state"] = out.point_data["state_0"]
    out.field_data["scene"] = [scene.name]
    out.field_data["lb_resolution"] = [int(lb_resolution)]
    out.point_data["receiver_offset"] = lift
    out.field_data["adaptive"] = [int(bool(adaptive))]
    return out


def adaptive_vertex_occlusion(setup, points, edges, spacing, progress=None):
    """Mesh-space adaptive evaluation (the image method's idea on a mesh; docs/design.md §7).

    1. Exact occlusion at a coarse subset: one vertex per cube of side ``spacing``.
    2. Every other vertex gets the inverse-distance mean of its 4 nearest
       exact vertices (exactly 0 or 1 where they all agree).
    3. Every edge whose two ends differ in state has its ends computed
       exactly, and so has every vertex estimated to be in penumbra; the
       others are interpolated again, and this repeats until nothing new is
       computed.  State boundaries are thus traced exactly along the mesh
       and penumbrae computed exactly; only regions of one state (lit or
       umbra, where occlusion is constant) are interpolated.

    Returns
    -------
    occlusion : (N,) float64
    exact : (N,) bool
        Where the value was computed exactly.
    """
    from scipy.spatial import cKDTree

    n = len(points)
    occ = np.zeros(n)
    exact = np.zeros(n, bool)
    if n == 0:
        return occ, exact
    cell = np.floor((points - points.min(axis=0)) / spacing).astype(np.int64)
    _, first = np.unique(cell, axis=0, return_index=True)
    seed = np.zeros(n, bool)
    seed[first] = True

    def evaluate(mask):
        idx = np.nonzero(mask & ~exact)[0]
        if len(idx):
            occ[idx] = setup.occlusion(points[idx], progress)
            exact[idx] = True
        return len(idx)

    def interpolate():
        rest, known = np.nonzero(~exact)[0], np.nonzero(exact)[0]
        if len(rest) == 0:
            return
        k = min(4, len(known))
        dist, nearest = cKDTree(points[known]).query(points[rest], k=k)
        dist, nearest = dist.reshape(len(rest), k), nearest.reshape(len(rest), k)
        w = 1.0 / np.maximum(dist, 1e-300)
        vals = occ[known][nearest]
        same = (vals == vals[:, :1]).all(axis=1)
        occ[rest] = np.where(same, vals[:, 0], (w * vals).sum(axis=1) / w.sum(axis=1))

    evaluate(seed)
    interpolate()
    while len(edges):
        state = occlusion_state(occ)
        differ = state[edges[:, 0]] != state[edges[:, 1]]
        todo = state == 1  # an estimated penumbra: the occlusion varies there, compute it
        todo[edges[differ].ravel()] = True
        if evaluate(todo) == 0:
            break
        interpolate()
    return occ, exact


def export_field(field, path):
    """Write a field atomically; the format follows the suffix.

    ``.vtp`` (or any PyVista format): the PolyData with all arrays;
    ``.npz``: ``points`` and every ``occlusion*`` / ``state*`` / ``exact*``
    array; ``.csv``: one row per point, ``x, y, z`` then those arrays.
    """
    from pathlib import Path

    from .io import atomic_path, save_npz, save_polydata

    path = Path(path)
    names = [k for k in field.point_data.keys() if k.startswith(("occlusion", "state", "exact"))]
    if path.suffix.lower() == ".npz":
        save_npz(path, points=np.asarray(field.points), **{k: np.asarray(field.point_data[k]) for k in names})
    elif path.suffix.lower() == ".csv":
        cols = [np.asarray(field.points)] + [np.asarray(field.point_data[k], float)[:, None] for k in names]
        with atomic_path(path) as tmp:
            np.savetxt(tmp, np.hstack(cols), delimiter=",", header=",".join(["x", "y", "z"] + names),
                       comments="", fmt="%.10g")
    else:
        save_polydata(field, path)
