"""Occlusion fields on the vertices of a scene's receiving meshes, or of any mesh.

The receivers are every mesh with ``receives_shadows``.  By default they
are *refined along the shadow* (:mod:`.refine`, docs/design.md §13): a
modest start, then conforming bisection of every edge across which the
state changes, down to each light's minimum edge, with the exact occlusion
at every vertex; ``refine=False`` keeps them (or subdivides them uniformly
to ``max_edge``).  Each vertex's query point is the vertex after the
shadow-terminator treatment (``terminator``), lifted along its normal by
``offset`` (default: each mesh's own, ``config.RECEIVER_OFFSET`` = 1e-4 of
that mesh's diagonal, see :func:`.scene.scene.receiver_offset`) so that a
surface does not shadow itself through rounding; point arrays
``receiver_offset`` and ``query_points`` record them (:func:`receiver_points`).
The side that is shaded is the side the normals point to (outward for
closed primitives, "up" for the sheets of the shipped scenes).

The result is a :class:`pyvista.PolyData` (all receivers merged) with point
arrays ``occlusion_<k>`` (float64) and ``state_<k>`` (int8: 0 lit,
1 penumbra, 2 umbra) per light ``k``, plus ``occlusion`` / ``state`` when
the scene has one light; cell array ``mesh_id``; field data recording the
settings and timings.
"""

from __future__ import annotations

import time
from typing import TYPE_CHECKING

import numpy as np

from . import config, memory
from .api import ShadowSetup, occlusion_state
from .scene.mesh import levels_for_edge, subdivide, subdivided_counts
from .scene.scene import receiver_offset

if TYPE_CHECKING:
    import os
    from collections.abc import Callable, Sequence

    import pyvista
    from numpy.typing import ArrayLike

    from .scene.mesh import Mesh
    from .scene.scene import Scene

    #: a longest edge: one length (scene units), or one per receiving mesh
    Edges = float | Sequence[float] | None


def _lengths(value, source, name, shape):
    """``value`` as a float64 array of ``shape`` (broadcast), every entry a positive finite length; else a
    :class:`.errors.SceneError` naming ``name``."""
    out = np.broadcast_to(np.asarray(value, np.float64), shape).copy()
    if not np.all(np.isfinite(out) & (out > 0)):
        from .errors import SceneError

        raise SceneError(source, name, f"positive lengths (scene units), got {np.asarray(value).tolist()}")
    return out


def _per_receiver(scene, max_edge):
    """``max_edge`` (None, one length, or one per receiving mesh) as a list, one per receiving mesh."""
    ks = scene.receivers()
    if max_edge is not None:
        _lengths(max_edge, scene.source, "max_edge", np.shape(max_edge))
    if max_edge is None or np.ndim(max_edge) == 0:
        return [max_edge] * len(ks)
    return [float(e) for e in np.broadcast_to(np.asarray(max_edge, np.float64), (len(ks),))]


def receiver_meshes(scene: Scene, max_edge: Edges = None) -> list[tuple[int, Mesh]]:
    """The scene's receiving meshes ``(index, mesh)``, subdivided uniformly so no edge is longer than ``max_edge``.

    Parameters
    ----------
    scene : Scene
        Its meshes with ``receives_shadows`` are the receivers.
    max_edge : float or sequence of float, optional
        Longest edge (scene units): one length, or one per receiving mesh.  None keeps the meshes as
        they are.

    Returns
    -------
    list of (int, Mesh)
        The index of each receiving mesh in ``scene.meshes`` and the mesh, subdivided if asked.

    Raises
    ------
    SceneError
        When ``max_edge`` holds a length that is not positive and finite.
    """
    out = []
    for k, e in zip(scene.receivers(), _per_receiver(scene, max_edge)):
        m = scene.meshes[k]
        if e is not None and m.n_faces:
            m = subdivide(m, levels_for_edge(m, e))
        out.append((k, m))
    return out


def receiver_count(scene: Scene, max_edge: Edges = None) -> int:
    """Number of receiver vertices :func:`receiver_meshes` gives, counted without subdividing (progress bars).

    Parameters
    ----------
    scene : Scene
        Its meshes with ``receives_shadows`` are the receivers.
    max_edge : float or sequence of float, optional
        As for :func:`receiver_meshes`.

    Returns
    -------
    int
        The number of vertices.
    """
    return sum(subdivided_counts(m, levels_for_edge(m, e) if e is not None and m.n_faces else 0)[0]
               for m, e in zip((scene.meshes[k] for k in scene.receivers()), _per_receiver(scene, max_edge)))


def start_count(scene: Scene, max_edge: Edges) -> int:
    """About how many vertices a refined field's start has.

    The start is the receivers with every edge longer than ``max_edge`` bisected: a right triangle of
    hypotenuse ``e`` has area ``e^2 / 4`` and there are about half as many vertices as triangles, so a
    face adds ``2 area / e^2``.

    Parameters
    ----------
    scene : Scene
        Its meshes with ``receives_shadows`` are the receivers.
    max_edge : float or sequence of float or None
        The start's longest edge (scene units): one, or one per receiving mesh; None: the meshes as they are.

    Returns
    -------
    int
        The estimated number of vertices.
    """
    n = 0
    for m, e in zip((scene.meshes[k] for k in scene.receivers()), _per_receiver(scene, max_edge)):
        n += m.n_vertices
        if e is not None and m.n_faces:
            n += int(np.ceil((2.0 * m.face_areas() / (e * e)).sum()))
    return n


def require_memory(scene: Scene, max_edge: Edges, refine: bool = False) -> None:
    """Refuse a field whose vertices at ``max_edge`` would not fit in memory.

    The vertices are counted uniformly subdivided (:func:`receiver_count`), or with ``refine`` at the
    start of refinement (:func:`start_count`).

    Parameters
    ----------
    scene : Scene
        Its meshes with ``receives_shadows`` are the receivers.
    max_edge : float or sequence of float or None
        Longest edge (scene units): one, or one per receiving mesh.
    refine : bool, default False
        Count the start of a refined field rather than a uniform subdivision.

    Raises
    ------
    EngineError
        When the estimate exceeds :func:`lightbuffer_viz.memory.budget`.
    """
    n_vert = start_count(scene, max_edge) if refine else receiver_count(scene, max_edge)
    shortest = min((e for e in _per_receiver(scene, max_edge) if e is not None), default=None)
    memory.require(n_vert * memory.BYTES_PER_FIELD_VERTEX + scene.n_triangles * memory.BYTES_PER_TRIANGLE,
                   f"a field of {n_vert:,} receiver vertices"
                   + (f" (edges of at most {shortest:g})" if shortest else ""),
                   "raise the largest edge (max_edge, lbviz field --max-edge) or use coarser receivers")


def refinement_edges(scene: Scene, vertices: ArrayLike) -> tuple[float, np.ndarray]:
    """Default edges of a field refined on a surface with these ``vertices``: ``(start_edge, min_edge)``.

    Both follow the receiving surface's own size, not the scene's (a far,
    unrelated object changes nothing), like its receiver offset; a scene's
    field uses its largest receiver's (:func:`largest_receiver`).

    Parameters
    ----------
    scene : Scene
        Supplies the lights.
    vertices : (N, 3) array_like of float
        The receiving surface's vertices (world coordinates).

    Returns
    -------
    start_edge : float
        Scene units: refinement starts from the receivers with every edge
        longer than this bisected, ``config.FIELD_START_EDGE`` of the surface's
        bounding diagonal ``D``.
    min_edge : (L,) float64 ndarray
        Per light, the shortest edge split for that light, ``1 / config.EDGES_PER_PENUMBRA`` of
        its *typical penumbra width* there: its angular size seen from the surface's centre (the
        larger side of its luxel grid over its distance) times an occluder
        ``config.PENUMBRA_GAP x D`` away.  Narrower penumbrae (contact
        shadows) are traced down to ``min_edge``; a point light's hard edge to
        ``start_edge / 32``.  Always within ``[start_edge / 64, start_edge]``.
    """
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    lo, hi = (v.min(0), v.max(0)) if len(v) else (np.zeros(3), np.zeros(3))
    diag = float(np.linalg.norm(hi - lo))
    start = diag * config.FIELD_START_EDGE
    out = []
    for light in scene.lights:
        x0, x1, y0, y1 = light.extent
        # a distant light's extent is already an angle (tangent coordinates); a finite one's over its distance
        dist = 1.0 if light.is_distant else float(np.linalg.norm(light.center - 0.5 * (lo + hi)))
        width = 0.0 if light.is_point else max(x1 - x0, y1 - y0) / max(dist, 1e-300) * diag * config.PENUMBRA_GAP
        edge = width / config.EDGES_PER_PENUMBRA if width > 0 else start / 32
        out.append(min(max(edge, start / 64), start))
    return start, np.array(out, np.float64)


def largest_receiver(scene: Scene) -> Mesh:
    """The receiving mesh with the largest bounding diagonal.

    It is the size the defaults of a scene's refined field follow (:func:`refinement_edges`), so a small
    or far object added changes nothing.

    Parameters
    ----------
    scene : Scene
        Its meshes with ``receives_shadows`` are the candidates.

    Returns
    -------
    Mesh
        The largest receiving mesh.
    """
    return max((scene.meshes[k] for k in scene.receivers()),
               key=lambda m: float(np.linalg.norm(np.ptp(m.vertices, axis=0))) if m.n_vertices else -1.0)


def uniform_edge(scene: Scene, share: float = config.FIELD_UNIFORM_EDGE) -> float:
    """The default longest edge of a uniform field: ``share`` of the meshes' diagonal (scene units).

    What ``lbviz field --uniform`` and the GUI's uniform and adaptive fields subdivide the receivers to
    (the one default, ``config.FIELD_UNIFORM_EDGE``).

    Parameters
    ----------
    scene : Scene
        The scene (its :attr:`~lightbuffer_viz.scene.scene.Scene.geometry_size`, the lights left out).
    share : float, default ``config.FIELD_UNIFORM_EDGE``
        The edge as a share of the diagonal.

    Returns
    -------
    float
    """
    return scene.geometry_size * float(share)


def scene_field(scene: Scene, lb_resolution: int = config.DEFAULT_LB_RESOLUTION, max_edge: Edges = None,
                offset: float | None = None, progress: Callable[[int], object] | None = None, adaptive: bool = False,
                compare: bool = False, refine: bool = True, min_edge: float | ArrayLike | None = None,
                tolerance: float = config.FIELD_TOLERANCE, terminator: str = "smooth",
                max_vertices: int | None = None) -> tuple[pyvista.PolyData, dict[str, float]]:
    """Occlusion of every light at every receiver vertex, as a PyVista PolyData.

    Parameters
    ----------
    scene : Scene
        Its receiving meshes carry the field; its lights and shadow casters make it.
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B`` of each light buffer.
    max_edge : float or sequence of float, optional
        Subdivide receivers uniformly until no edge is longer (scene units; one, or one per
        receiving mesh).  With ``refine`` this is the start (default
        :func:`refinement_edges`); without, None keeps the receivers as they are.
    offset : float, optional
        Normal offset of the receiver points (scene units); default each
        receiving mesh's own (:func:`.scene.scene.receiver_offset`).
    progress : callable, optional
        ``progress(k)`` after each chunk of ``k`` point evaluations.
    adaptive, compare, refine, min_edge, tolerance, terminator, max_vertices
        As for :func:`occlusion_field`.

    Returns
    -------
    field : pyvista.PolyData
        The field (see :func:`occlusion_field`), with cell array ``mesh_id``.
    timings : dict
        ``light_<k>_build_s``, ``light_<k>_occlusion_s``, ``light_<k>_mean_candidates`` (not adaptive),
        and ``refine_s`` (the splitting, with refinement).

    Raises
    ------
    SceneError
        When no mesh receives shadows, or for an invalid setting (see :func:`occlusion_field`).
    EngineError
        When the field's vertices would not fit in memory.
    """
    from .errors import SceneError
    from .refine import Base

    ks = scene.receivers()
    if not ks:
        raise SceneError(scene.source, "meshes", "no mesh receives shadows (receives_shadows = false on all): "
                         "a field needs at least one receiving mesh")
    own = scene.receiver_offsets()
    lift = [own[k] if offset is None else float(offset) for k in ks]
    base = Base.from_meshes([scene.meshes[k] for k in ks], lift)
    if refine:
        start, shortest = refinement_edges(scene, largest_receiver(scene).vertices)
        max_edge = start if max_edge is None else max_edge
        min_edge = shortest if min_edge is None else min_edge
    require_memory(scene, max_edge, refine)
    field = _field(base, scene, lb_resolution, max_edge, refine, min_edge, tolerance, terminator, max_vertices,
                   adaptive, None, compare, progress)
    field.cell_data["mesh_id"] = np.asarray(ks, np.int32)[np.asarray(field.cell_data["base_part"])]
    del field.cell_data["base_part"]
    timings = {k: float(field.field_data[k][0]) for k in field.field_data.keys()
               if k == "refine_s" or k.startswith("light_") and k.endswith(("_build_s", "_occlusion_s",
                                                                                "_mean_candidates"))}
    return field, timings


def vertex_areas(field: pyvista.PolyData) -> np.ndarray:
    """Each vertex's share of the surface, a third of the area of every triangle around it.

    Parameters
    ----------
    field : pyvista.PolyData
        A triangulated surface (a field).

    Returns
    -------
    (N,) float64 ndarray
        Scene units squared; the weights of :func:`state_area_shares`.
    """
    pts = np.asarray(field.points, np.float64)
    out = np.zeros(len(pts))
    if field.n_cells:
        f = np.asarray(field.regular_faces)
        area = 0.5 * np.linalg.norm(np.cross(pts[f[:, 1]] - pts[f[:, 0]], pts[f[:, 2]] - pts[f[:, 0]]), axis=1)
        for c in range(3):
            np.add.at(out, f[:, c], area / 3.0)
    return out


def state_area_shares(field: pyvista.PolyData, light: int = 0) -> np.ndarray:
    """(3,) float64: the shares of the field's surface *area* lit, in penumbra and in umbra for ``light``.

    Each vertex stands for a third of the triangles around it
    (:func:`vertex_areas`), so the shares do not depend on how finely a
    region happens to be subdivided, as counts of vertices would.

    Parameters
    ----------
    field : pyvista.PolyData
        A field with point array ``state_<light>``.
    light : int, default 0
        Index of the light.

    Returns
    -------
    (3,) float64 ndarray
        Lit, penumbra and umbra shares; they sum to 1 (zeros for a surface without area).
    """
    state = np.asarray(field.point_data[f"state_{light}"])
    w = vertex_areas(field)
    total = w.sum()
    if not total > 0:
        return np.zeros(3)
    return np.array([w[state == s].sum() / total for s in range(3)])


def receiver_points(field: pyvista.PolyData) -> np.ndarray:
    """The points a field was evaluated at.

    Parameters
    ----------
    field : pyvista.PolyData
        A field with point array ``query_points``.

    Returns
    -------
    (N, 3) float64 ndarray
        Point array ``query_points``: its vertices after the terminator treatment, lifted along
        ``Normals`` by ``receiver_offset`` (world coordinates).
    """
    return np.asarray(field.point_data["query_points"], np.float64)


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


def occlusion_field(mesh: Mesh | pyvista.DataSet, scene: Scene, lb_resolution: int = config.DEFAULT_LB_RESOLUTION,
                    offset: float | ArrayLike | None = None, adaptive: bool = False,
                    coarse_spacing: float | None = None, compare: bool = False,
                    progress: Callable[[int], object] | None = None, refine: bool = True,
                    max_edge: float | None = None, min_edge: float | ArrayLike | None = None,
                    tolerance: float = config.FIELD_TOLERANCE, terminator: str = "smooth",
                    max_vertices: int | None = None) -> pyvista.PolyData:
    """Occlusion and state of every light of ``scene`` on the surface ``mesh``.

    Parameters
    ----------
    mesh : lightbuffer_viz.Mesh or pyvista.DataSet
        The receiving surface (triangulated if needed).  The shadow-query
        point of each vertex is lifted along its normal by ``offset``.
    scene : Scene
        Supplies the lights and the shadow casters.
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B`` of each light buffer.
    offset : float or (N,) array_like of float, optional
        Normal offset of the query points (scene units: one number, or one per point when the mesh is
        used as it is; default :func:`.scene.scene.receiver_offset` of the mesh's own points).
    adaptive : bool, default False
        Mesh-space adaptive evaluation (:func:`adaptive_vertex_occlusion`):
        exact on a coarse subset and along every edge whose ends differ in
        state, interpolated elsewhere (with ``refine=False`` only).
    coarse_spacing : float, optional
        Spacing of the coarse subset (default: the scene's mesh diagonal / 40).
    compare : bool, default False
        With ``adaptive``, also compute the all-exact field and record the
        error (field data ``light_<k>_max_error``, ``..._rms_error``,
        ``..._state_differs``).
    progress : callable, optional
        ``progress(k)`` after each chunk of ``k`` point evaluations.
    refine : bool, default True
        Refinement that follows the shadow (:mod:`lightbuffer_viz.refine`,
        docs/design.md §13): start from ``mesh`` subdivided to ``max_edge``,
        compute exactly at every vertex, and split (conformingly) every edge
        whose ends differ in state or in occlusion by more than ``tolerance``,
        down to ``min_edge``.  False: the vertices of ``mesh`` (subdivided
        uniformly to ``max_edge`` if given).
    max_edge : float, optional
        Uniform subdivision first, to edges of at most this (scene units);
        with ``refine`` default ``config.FIELD_START_EDGE`` of the mesh's diagonal.
    min_edge : float or (L,) array_like, optional
        Per light, the shortest edge refinement splits (scene units); default
        :func:`refinement_edges`' (an eighth of the light's typical penumbra width).
    tolerance : float, default ``config.FIELD_TOLERANCE``
        Largest occlusion difference left along an edge longer than ``min_edge``.
    terminator : {"smooth", "none"}, default "smooth"
        Shadow-terminator treatment of the query points
        (:func:`lightbuffer_viz.refine.query_points`): "smooth" shifts them
        toward the smooth surface the vertex normals describe (Hanika 2021)
        and puts vertices on B-spline patches on the true surface; "none"
        queries the flat triangles themselves (faceted self-shadows).
    max_vertices : int, optional
        Stop refining before exceeding this many vertices (default: what fits in memory).

    Returns
    -------
    pyvista.PolyData
        Point arrays ``occlusion_<k>`` (float64, the share of light ``k``
        hidden), ``state_<k>`` (int8: 0 lit, 1 penumbra, 2 umbra) per light,
        ``occlusion`` / ``state`` for one light, ``Normals``,
        ``receiver_offset`` (float64, scene units), ``query_points`` ((N, 3)
        float64, where the occlusion was computed), ``exact_<k>`` (uint8,
        adaptive only: 1 where computed exactly); field data with the
        settings (``refine``, ``min_edge_<k>``, ``tolerance``, ``terminator``,
        ``start_vertices``, ``refine_passes``, ``refine_stopped``), timings and counts.

    Raises
    ------
    SceneError
        For an invalid setting: an unknown ``terminator``, ``adaptive`` with ``refine``, a
        ``tolerance`` outside (0, 1], lengths that are not positive, or one offset per point with a
        mesh that is refined or subdivided.
    EngineError
        When a refined field's start would exceed ``max_vertices``.

    Examples
    --------
    >>> import pyvista as pv, lightbuffer_viz as lb      # doctest: +SKIP
    >>> scene = lb.load_scene("data/scenes/sphere_on_plane.toml")  # doctest: +SKIP
    >>> ground = pv.Plane(i_size=10, j_size=10, i_resolution=100, j_resolution=100)  # doctest: +SKIP
    >>> field = ground.lightbuffer.occlusion(scene)       # doctest: +SKIP
    """
    from .refine import Base
    from .scene.mesh import Mesh

    pts, faces, normals = _mesh_arrays(mesh)
    if not np.all(np.linalg.norm(normals, axis=1) > 0):
        normals = None  # some vertex has no normal (no face around it): computed ones, zero there
    m = mesh if isinstance(mesh, Mesh) else Mesh(pts, faces, normals, name="receiver", source="occlusion_field")
    lift = None
    if offset is None:
        offset = receiver_offset(pts)
    elif np.ndim(offset):
        if refine or max_edge is not None:
            from .errors import SceneError

            raise SceneError("occlusion_field", "offset", "one offset per point needs the mesh used as it is "
                             "(refine=False and no max_edge); give one number instead")
        lift = np.broadcast_to(np.asarray(offset, np.float64), (len(pts),)).copy()
        offset = 0.0
    base = Base.from_meshes([m], [float(offset)])
    if refine:
        start, shortest = refinement_edges(scene, pts)
        max_edge = start if max_edge is None else max_edge
        min_edge = shortest if min_edge is None else min_edge
    field = _field(base, scene, lb_resolution, max_edge, refine, min_edge, tolerance, terminator, max_vertices,
                   adaptive, coarse_spacing, compare, progress, lift)
    del field.cell_data["base_part"]
    return field


def _field(base, scene, lb_resolution, max_edge, refine, min_edge, tolerance, terminator, max_vertices,
           adaptive, coarse_spacing, compare, progress, lift=None):
    """The field of ``scene``'s lights on ``base`` (a :class:`.refine.Base`): subdivided to ``max_edge``
    (None, or one or (P,) per mesh of ``base``), then refined (``min_edge``: one, (L,) per light or (P, L))
    or not; see :func:`occlusion_field`.  Cell array ``base_part`` indexes ``base.meshes``."""
    import pyvista as pv

    from .engine.bits import rows_to_bool
    from .errors import SceneError
    from .refine import (TERMINATORS, curved_vertices, query_points, refine as refine_surface, split_longer,
                         start_surface, tangent_cut, vertex_lifts)

    if terminator not in TERMINATORS:
        raise SceneError("field", "terminator", f"allowed: {', '.join(TERMINATORS)}; got {terminator!r}")
    if refine and adaptive:
        raise SceneError("field", "adaptive", "mesh-adaptive interpolation works on given vertices: "
                         "use it with refine=False (refinement computes every vertex exactly)")
    if not (np.isfinite(tolerance) and 0 < tolerance <= 1):
        raise SceneError("field", "tolerance", f"an occlusion difference in (0, 1], got {tolerance!r}")
    n_lights = len(scene.lights)
    t_start = time.perf_counter()
    n_parts = len(base.meshes)
    if max_edge is not None:
        max_edge = _lengths(max_edge, "field", "max_edge", (n_parts,))
    on_surface = terminator == "smooth"
    if max_vertices is None:
        max_vertices = int(memory.budget() // memory.BYTES_PER_FIELD_VERTEX)
    if refine:  # a modest start: only the edges longer than max_edge are split
        surf = start_surface(base, base.meshes, on_surface)
        if max_edge is not None:
            try:
                surf = split_longer(base, surf, max_edge, on_surface, max_vertices)
            except MemoryError:
                from .errors import EngineError

                raise EngineError(f"a refined field starting from edges of at most {float(np.min(max_edge)):g} "
                                  f"would pass {max_vertices:,} vertices (what fits in memory): raise the start "
                                  "edge (max_edge, lbviz field --max-edge) or use coarser receivers") from None
    else:
        meshes = [subdivide(m, levels_for_edge(m, max_edge[k])) if max_edge is not None and m.n_faces else m
                  for k, m in enumerate(base.meshes)]
        surf = start_surface(base, meshes, on_surface)
    setups, build_s = [], []
    for li in range(n_lights):
        t = time.perf_counter()
        setups.append(ShadowSetup(scene, li, lb_resolution))
        build_s.append(time.perf_counter() - t)
    occ_s, candidates = np.zeros(n_lights), np.zeros(n_lights)

    def occlusion(li, q, normals, curved):
        """Light ``li``'s occlusion at query points ``q`` (with the smooth normals there, and whether on a
        curved face)."""
        t = time.perf_counter()
        setup = setups[li]
        rows, stats = setup.rows(q, progress)
        out = setup.occlusion_from_rows(rows)
        if terminator == "smooth":  # nothing behind the smooth surface's tangent plane is seen
            lt = scene.lights[li]
            cut, above = tangent_cut(q, normals, lt.luxel_directions() if lt.is_distant else lt.luxel_positions(),
                                     curved, directions=lt.is_distant)
            if len(cut):
                out[cut] = setup.occlusion_from_visible(rows_to_bool(rows[cut], setup.light.mask) & above)
        candidates[li] += float(stats[:, 1].sum()) if len(stats) else 0.0
        occ_s[li] += time.perf_counter() - t
        return out

    recorded = []  # (query points, curved) as evaluated: every vertex's once, in vertex order

    def evaluate(s, idx):
        q = query_points(base, s, terminator, lift, idx)
        curved = curved_vertices(base, s, idx)
        recorded.append((q, curved))
        return np.stack([occlusion(li, q, s.normals[idx], curved) for li in range(n_lights)], axis=1) \
            if n_lights else np.zeros((len(idx), 0))

    info = {"passes": 0, "start_vertices": surf.n_vertices, "stopped": ""}
    exact = None
    if refine:
        min_edge = np.asarray(min_edge, np.float64)
        min_edge = _lengths(min_edge if min_edge.ndim == 2 else min_edge.reshape(1, -1), "field", "min_edge",
                            (n_parts, n_lights))
        surf, occ, info = refine_surface(base, surf, evaluate, min_edge, tolerance, on_surface, max_vertices)
    elif adaptive:
        from .refine import edge_table

        points = query_points(base, surf, terminator, lift)
        curved = curved_vertices(base, surf)
        edges = edge_table(surf.faces, surf.n_vertices)[0]
        spacing = coarse_spacing or scene.geometry_size / 40
        occ, exact = np.empty((surf.n_vertices, n_lights)), np.empty((surf.n_vertices, n_lights), bool)
        for li in range(n_lights):
            occ[:, li], exact[:, li] = adaptive_vertex_occlusion(
                lambda idx, li=li: occlusion(li, points[idx], surf.normals[idx], curved[idx]), points, edges,
                spacing)
    else:
        occ = evaluate(surf, np.arange(surf.n_vertices))
    total_s = time.perf_counter() - t_start

    f = surf.faces
    out = pv.PolyData(surf.vertices, np.hstack([np.full((len(f), 1), 3), f]).ravel() if len(f) else None)
    out.point_data["Normals"] = surf.normals
    if recorded:
        q, curved = np.concatenate([r[0] for r in recorded]), np.concatenate([r[1] for r in recorded])
    else:  # (mesh-adaptive: computed once above)
        q = points
    assert len(q) == surf.n_vertices
    for li, light in enumerate(scene.lights):
        o = occ[:, li].copy()
        out.point_data[f"occlusion_{li}"] = o
        out.point_data[f"state_{li}"] = occlusion_state(o)
        if exact is not None:
            out.point_data[f"exact_{li}"] = exact[:, li].astype(np.uint8)
            out.field_data[f"light_{li}_exact_vertices"] = [int(exact[:, li].sum())]
            if compare:
                full = occlusion(li, q, surf.normals, curved)
                err = np.abs(o - full)
                out.field_data[f"light_{li}_max_error"] = [float(err.max()) if len(err) else 0.0]
                out.field_data[f"light_{li}_rms_error"] = [float(np.sqrt(np.mean(err ** 2))) if len(err) else 0.0]
                out.field_data[f"light_{li}_state_differs"] = [
                    float(np.mean(occlusion_state(o) != occlusion_state(full))) if len(err) else 0.0]
        else:
            out.field_data[f"light_{li}_mean_candidates"] = [candidates[li] / max(surf.n_vertices, 1)]
        out.field_data[f"light_{li}_build_s"] = [build_s[li]]
        out.field_data[f"light_{li}_occlusion_s"] = [occ_s[li]]
        out.field_data[f"light_{li}_name"] = [light.name]
        out.field_data[f"light_{li}_luxels"] = [light.n_luxels]
        if refine:
            out.field_data[f"min_edge_{li}"] = min_edge[:, li]  # per receiving mesh
    if n_lights == 1:
        out.point_data["occlusion"] = out.point_data["occlusion_0"]
        out.point_data["state"] = out.point_data["state_0"]
    out.point_data["receiver_offset"] = vertex_lifts(base, surf) if lift is None else lift
    out.point_data["query_points"] = q
    out.point_data["curved"] = curved.astype(np.uint8)
    out.cell_data["base_part"] = base.part[surf.base] if len(f) else np.zeros(0, np.int64)
    out.field_data["scene"] = [scene.name]
    out.field_data["lb_resolution"] = [int(lb_resolution)]
    out.field_data["adaptive"] = [int(bool(adaptive))]
    out.field_data["refine"] = [int(bool(refine))]
    out.field_data["terminator"] = [terminator]
    out.field_data["max_edge"] = [np.nan] if max_edge is None else max_edge  # per receiving mesh
    out.field_data["tolerance"] = [float(tolerance)]
    out.field_data["start_vertices"] = [int(info["start_vertices"])]
    out.field_data["refine_passes"] = [int(info["passes"])]
    out.field_data["refine_stopped"] = [info["stopped"] or "no"]
    out.field_data["refine_s"] = [max(0.0, total_s - float(occ_s.sum()) - float(sum(build_s)))]
    return out


def adaptive_vertex_occlusion(exact_occlusion: Callable[[np.ndarray], np.ndarray], points: np.ndarray,
                              edges: np.ndarray, spacing: float) -> tuple[np.ndarray, np.ndarray]:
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

    Parameters
    ----------
    exact_occlusion : callable
        ``exact_occlusion(idx) -> (len(idx),) float64``: the exact occlusion at ``points[idx]``.
    points : (N, 3) float64 ndarray
        The mesh's vertices (or their query points), world coordinates.
    edges : (E, 2) int64 ndarray
        The mesh's edges.
    spacing : float
        Side of the cubes of the coarse subset (scene units).

    Returns
    -------
    occlusion : (N,) float64 ndarray
        The occlusion at every point, exact or interpolated.
    exact : (N,) bool ndarray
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
            occ[idx] = exact_occlusion(idx)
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


def export_field(field: pyvista.PolyData, path: str | os.PathLike) -> None:
    """Write a field atomically; the format follows the suffix.

    ``.vtp`` (or any PyVista format): the PolyData with all arrays;
    ``.npz``: ``points`` and every ``occlusion*`` / ``state*`` / ``exact*``
    array; ``.csv``: one row per point, ``x, y, z`` then those arrays.

    Parameters
    ----------
    field : pyvista.PolyData
        The field (:func:`scene_field`, :func:`occlusion_field`).
    path : str or os.PathLike
        The file to write (its folder is made if needed).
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
