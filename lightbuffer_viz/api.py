"""Public occlusion API: scene + points -> occlusion / luxel visibility.

This is the orchestration between the scene model and the engine: it turns
a light into the engine's arrays (:class:`ShadowSetup`, built once and
reused), validates points at the edge, and runs the kernels in independent
chunks of points.

Points are taken **as given**.  A caller shading a surface should offset
its points along the surface normal (``lightbuffer_viz.fields`` uses
``scene.scene.receiver_offset``: 1e-4 of the surface's own size) so the surface does not
shadow itself through rounding.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from . import config, memory
from .engine import hierarchy_occlusion as ho
from .engine.bits import rows_to_bool
from .engine.hierarchy import build_topology, convex_solid_faces, for_light
from .engine.light_buffer import build_light_buffer
from .engine.light_space import LightFrame, to_light
from .engine.luxels import make_luxels
from .engine.occlusion import lightbuffer_visibility, occlusion_from_rows, trace_point
from .engine.point_grid import build_point_grid, convex_back_faces, grid_points_visibility, grid_visibility
from .engine.project import MAX_POLY, project_vertices
from .engine.reference import reference_ray_visibility, reference_visibility
from .errors import SceneError
from .scene.validate import describe, integer, real_array

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    from numpy.typing import ArrayLike

    from .engine.hierarchy import Topology
    from .scene.scene import Scene

METHODS = ("clusters", "lightbuffer", "reference")
#: the exact engines: the cluster hierarchy (default; docs/design.md §9) and the paper's light buffer
ENGINES = ("clusters", "lightbuffer")
STATE_NAMES = ("lit", "penumbra", "umbra")
#: the one refusal of what distant lights do not run on yet
DISTANT_ONLY = "renders of distant lights run on the clusters engine (engine='clusters')"
#: a distant light's culling rectangle on d = 0: the whole plane, as far as float64 goes (hierarchy._planes)
DISTANT_CLIP = np.array([-1e300, 1e300, -1e300, 1e300])


class ShadowSetup:
    """One light of a scene prepared for occlusion queries: its frame, luxels and acceleration structure.

    Parameters
    ----------
    scene : Scene
        The scene whose meshes cast the shadows.
    light : int or str, default 0
        Light index or name.
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B``: lb-regions per side of the paper's light buffer, 1..256 (speed
        only, never the result; used by ``engine="lightbuffer"`` and the views
        of the light buffer).
    engine : {"clusters", "lightbuffer"}, default "clusters"
        ``"clusters"`` (default): the cluster hierarchy, whose cost grows with
        the shadow's silhouette rather than the tessellation
        (:mod:`lightbuffer_viz.engine.hierarchy_occlusion`).  ``"lightbuffer"``:
        the paper's per-triangle walk through lb-regions
        (:mod:`lightbuffer_viz.engine.occlusion`).  Both compute the same
        predicate; they can differ only at ties.

    Attributes
    ----------
    build_seconds : float
        Time to build the engine's structure (after JIT compilation).

    Raises
    ------
    SceneError
        For an unknown light, an ``lb_resolution`` outside 1..256 or an unknown ``engine``.
    EngineError
        When the light structures of the scene's triangles would not fit in memory.
    """

    def __init__(self, scene: Scene, light: int | str = 0, lb_resolution: int = config.DEFAULT_LB_RESOLUTION,
                 engine: str = "clusters") -> None:
        self.scene = scene
        self.light_index = light
        self.light = scene.light(light)
        self.lb_resolution = integer(lb_resolution, scene.source, "lb_resolution", 1, config.MAX_LB_RESOLUTION)
        if engine not in ENGINES:
            raise SceneError(scene.source, "engine", f"must be one of {', '.join(map(repr, ENGINES))}; got {engine!r}")
        self.engine = engine
        memory.require(scene.n_triangles * memory.BYTES_PER_TRIANGLE, f"the light structures of {scene.n_triangles:,} "
                       "triangles", "use coarser meshes (a primitive's resolution, or a decimated mesh)")
        lt = self.light
        self.scale = scene.size
        self.distant = lt.is_distant
        if self.distant:
            # the frame's origin beyond the scene along the light's direction: every caster at d > 0, so the
            # plane d = 0 can hold each point's virtual luxels (docs/design.md §14; hierarchy_occlusion)
            self.frame = LightFrame(scene.center + self.scale * lt.direction, lt.u, lt.v, lt.w)
        else:
            self.frame = LightFrame(lt.center, lt.u, lt.v, lt.w)
        self._tris = None
        self.luxels = make_luxels(lt.mask, lt.samples, lt.cell_origin, lt.cell_size, lt.weight_grid(),
                                  lt.pattern == "grid" or lt.grid == (1, 1),
                                  1.0 if self.distant else self.scale, config.BOUND_SLACK, distant=self.distant)
        c = self.luxels.clip
        min_area = config.MIN_PROJECTED_AREA * (c[1] - c[0]) * (c[3] - c[2])
        self.tolerances = ho.Tolerances(float(self.scale), config.BOUND_SLACK, config.NEAR_PLANE, float(min_area))
        self._buffer = None
        self.hierarchy = None
        #: a one-luxel light's direction grid (engine "clusters"; engine/point_grid.py), else None
        self.grid = None
        t0 = time.perf_counter()
        if self.distant and engine == "clusters":
            # each point's virtual luxels may lie anywhere on d = 0: the triangles' plane-side culling bounds
            # are taken over the whole plane (a plane parallel to it is still culled, exactly)
            self.hierarchy = for_light(scene_topology(scene), self.frame, DISTANT_CLIP)
            self.kernel_args = (self.hierarchy, self.luxels, self.tolerances)
        elif engine == "clusters" and lt.n_luxels == 1:
            j, i = np.argwhere(lt.mask)[0]
            solids = convex_solid_faces(*scene.caster_mesh(), self.scale, config.DEGENERATE_AREA)
            skip = convex_back_faces(solids, self.frame, lt.samples[j, i], config.BOUND_SLACK * self.scale)
            self.grid = build_point_grid(self._tris_local(), np.arange(len(self.tris_world)), lt.samples[j, i],
                                         (j, i), config.BOUND_SLACK, config.NEAR_PLANE * self.scale, skip)
            self.kernel_args = (self.grid, self.luxels, self.tolerances)
        elif engine == "clusters":
            self.hierarchy = for_light(scene_topology(scene), self.frame, self.luxels.clip)
            self.kernel_args = (self.hierarchy, self.luxels, self.tolerances)
        else:
            lb, lx = self.buffer, self.luxels
            #: the kernels' view of this light: see engine.occlusion.point_rows
            self.kernel_args = (lb.kernel_tuple, (lx.rows, lx.samples, lx.lattice, lx.clip, lx.half, lx.grid),
                                tuple(self.tolerances))
        self.build_seconds = time.perf_counter() - t0

    def __repr__(self):
        lt = self.light
        if self.grid is not None:
            structure = f"direction grid {self.grid.shape[0]} x {self.grid.shape[1]} cells (a one-luxel light)"
        elif self.hierarchy is not None:
            structure = f"cluster hierarchy of {self.hierarchy.n_nodes:,} nodes"
        else:
            structure = f"light buffer B = {self.lb_resolution}"
        return (f"ShadowSetup: light {self.light_index} {lt.name!r} ({lt.shape}, {lt.n_luxels} luxels) of scene "
                f"{self.scene.name!r}; engine {self.engine!r}: {structure}, {self.n_triangles:,} caster triangles, "
                f"{self.nbytes / 2 ** 20:.1f} MB, built in {self.build_seconds:.3f} s")

    def _tris_local(self):
        return to_light(self.tris_world, self.frame)

    @property
    def tris_world(self) -> np.ndarray:
        """(T, 3, 3) float64 caster triangles (scene.caster_triangles(); made on first use)."""
        if self._tris is None:
            self._tris = self.scene.caster_triangles()
        return self._tris[0]

    @property
    def tri_mesh(self) -> np.ndarray:
        """(T,) int32 mesh index of each caster triangle."""
        self.tris_world  # noqa: B018 (made on first use)
        return self._tris[1]

    @property
    def buffer(self):
        """The paper's light buffer of this light (built on first use; the views of the method draw it).

        For a distant light it is orthographic (``buffer.orthographic``; docs/design.md §14): its ``window``
        ``(x0, y0, region_width, region_height)`` is in light-plane ``(a, b)`` along the light's ``u, v``
        (scene units, about this setup's ``frame``), not the screen ``(a/d, b/d)``, and a region lists the
        triangles whose ``(a, b)`` footprint touches it; there is no near window.
        """
        if self._buffer is None:
            self._buffer = build_light_buffer(self._tris_local(), self.lb_resolution, self.luxels.clip,
                                              self.scale, config.BOUND_SLACK, config.DEGENERATE_AREA,
                                              orthographic=self.distant)
        return self._buffer

    @property
    def n_triangles(self) -> int:
        """Caster triangles in the engine's structure (degenerate ones left out; the light buffer also leaves
        out those wholly behind the light's plane)."""
        if self.grid is not None:
            return len(self.grid.tri)
        return len(self.hierarchy.plane) if self.hierarchy is not None else len(self.buffer.tri)

    @property
    def nbytes(self) -> int:
        """Bytes of the engine's structure (beyond the scene's meshes)."""
        if self.grid is not None:
            return self.grid.nbytes
        if self.hierarchy is not None:
            return self.hierarchy.nbytes
        b = self.buffer
        return int(sum(getattr(b, f).nbytes for f in ("tri", "tri_index", "offsets", "items", "depth",
                                                       "region_dmin", "near_offsets", "near_items", "near_depth")))

    # ------------------------------------------------------------------ kernels
    def rows(self, points: ArrayLike, progress: Callable[[int], object] | None = None
             ) -> tuple[np.ndarray, np.ndarray]:
        """Visible luxel bit rows and the engine's counters for each point.

        Parameters
        ----------
        points : (N, 3) array_like of float
            World points, taken as given.
        progress : callable, optional
            ``progress(k)`` is called after each chunk of ``k`` points.

        Returns
        -------
        rows : (N, gy) uint64 ndarray
            Visible luxel bit rows (one row of bits per luxel row of the light).
        stats : (N, 3) or (N, 5) int64 ndarray
            Stats columns: nodes (clusters engine) or lb-regions (light buffer)
            visited, candidate triangles examined, triangles scan-converted; the
            clusters engine adds clusters filled, boundary edges filled and
            segment-triangle tests (leaf triangles against the last few segments).

        Raises
        ------
        SceneError
            When ``points`` is not an (N, 3) array of finite numbers.
        """
        return self._rows(_points(points, self.scene.source), progress)

    def _rows(self, pts, progress=None):
        """:meth:`rows` of points already validated ((N, 3) contiguous float64): on the cluster of an enclosing
        :func:`lightbuffer_viz.cluster.scheduler` block, else here."""
        from .cluster import cluster_rows, current

        session = current()
        if session is not None:
            return cluster_rows(self, pts, progress, session)
        return self._rows_local(pts, progress)

    def _rows_local(self, pts, progress=None):
        """:meth:`rows` of validated points in this process, chunk by chunk (:func:`.cluster.point_chunks`, the
        split the cluster path uses too; chunked only to report progress)."""
        from .cluster import chunk_ranges, point_chunks

        if self.grid is not None:  # the grid's kernel takes world points to light-local coordinates itself
            local = np.ascontiguousarray(pts, np.float64)
        else:
            local = np.ascontiguousarray(to_light(pts, self.frame))
        gy = len(self.luxels.rows)
        out_rows = np.empty((len(pts), gy), np.uint64)
        clusters = self.engine == "clusters"
        out_stats = np.empty((len(pts), ho.N_STATS if clusters else 3), np.int64)
        kernel = ho.hierarchy_visibility if clusters else lightbuffer_visibility
        if self.grid is not None:
            kernel = self._grid_visibility
        chunks = point_chunks(len(pts), None if progress is not None else len(pts))
        for s, e in chunk_ranges(chunks):
            kernel(local[s:e], *self.kernel_args, out_rows[s:e], out_stats[s:e])
            if progress is not None:
                progress(e - s)
        return out_rows, out_stats

    def _grid_visibility(self, points, grid, lux, tol, out_rows, out_stats):
        """A one-luxel light's visibility of world ``points`` through its direction grid, in parallel."""
        f = self.frame
        frame = np.stack([f.center, f.u, f.v, f.w])
        grid_visibility(points, grid, out_rows, out_stats, frame)

    def occlusion_from_rows(self, rows: np.ndarray) -> np.ndarray:
        """Occlusion from visible luxel bit rows: (N, gy) uint64 visible rows -> (N,) float64 occlusion.

        Parameters
        ----------
        rows : (N, gy) uint64 ndarray
            The bit rows of :meth:`rows`.

        Returns
        -------
        (N,) float64 ndarray
            Occlusion in [0, 1]: the (weighted) share of the light's luxels hidden.

        Raises
        ------
        SceneError
            When ``rows`` is not an (N, gy) uint64 array for this light.
        """
        gy = len(self.luxels.rows)
        if not isinstance(rows, np.ndarray) or rows.dtype != np.uint64 or rows.ndim != 2 or rows.shape[1] != gy:
            raise SceneError("ShadowSetup.occlusion_from_rows", "rows",
                             f"expected the (N, {gy}) uint64 bit rows of ShadowSetup.rows(), got {describe(rows)}")
        rows = np.ascontiguousarray(rows)
        out = np.empty(len(rows))
        occlusion_from_rows(rows, self.luxels.rows, self.luxels.weights, self.luxels.weighted, out)
        return out

    def occlusion(self, points: ArrayLike, progress: Callable[[int], object] | None = None) -> np.ndarray:
        """(N,) float64 occlusion in [0, 1] by this setup's engine.

        Streams: points go through :meth:`rows` in runs of ``config.STREAM_POINTS``, so the memory is the
        input, the output and one run's bit rows and counters.

        Parameters
        ----------
        points : (N, 3) array_like of float
            World points, taken as given.
        progress : callable, optional
            ``progress(k)`` is called after each chunk of ``k`` points.

        Returns
        -------
        (N,) float64 ndarray
            0 lit, 1 umbra.

        Raises
        ------
        SceneError
            When ``points`` is not an (N, 3) array of finite numbers.
        """
        pts = _points(points, self.scene.source)
        out = np.empty(len(pts))
        for s in range(0, len(pts), config.STREAM_POINTS):
            e = min(s + config.STREAM_POINTS, len(pts))
            out[s:e] = self.occlusion_from_rows(self._rows(pts[s:e], progress)[0])
        return out

    def visible(self, points: ArrayLike) -> np.ndarray:
        """(N, L) bool luxel visibility by this setup's engine, in luxel order (streamed like :meth:`occlusion`).

        Parameters
        ----------
        points : (N, 3) array_like of float
            World points, taken as given.

        Returns
        -------
        (N, L) bool ndarray
            Whether each point sees each of the light's ``L`` luxels, in ``light.luxel_positions()`` order.

        Raises
        ------
        SceneError
            When ``points`` is not an (N, 3) array of finite numbers.
        """
        pts = _points(points, self.scene.source)
        out = np.empty((len(pts), self.light.n_luxels), bool)
        for s in range(0, len(pts), config.STREAM_POINTS):
            e = min(s + config.STREAM_POINTS, len(pts))
            out[s:e] = rows_to_bool(self._rows(pts[s:e])[0], self.light.mask)
        return out

    def explain(self, point: ArrayLike) -> Explanation:
        """What the engine did for one world point: what it examined, filled, projected and hid.

        Parameters
        ----------
        point : (3,) array_like of float
            The world point.

        Returns
        -------
        Explanation
            Triangle indices refer to :attr:`tris_world` (mesh of each:
            :attr:`tri_mesh`).  The numbers are the engine's own, recorded
            during the same walk that computes the point's visibility: the
            hierarchy's nodes and filled clusters (``engine="clusters"``) or
            the light buffer's regions (``engine="lightbuffer"``).

        Raises
        ------
        SceneError
            When ``point`` is not three finite numbers.

        Notes
        -----
        A distant light (docs/design.md §14) is walked as the finite light on the frame's plane ``d = 0`` whose
        luxels sit at ``(a_p, b_p) + d_p τ`` (:func:`.engine.hierarchy_occlusion.distant_luxels`); the
        explanation records that walk, gives those virtual luxels (``virtual_luxels``) and expresses every
        projected polygon and outline in the light's tangent coordinates ``τ``, where the luxels are.
        """
        p = real_array(point, "ShadowSetup.explain", "point", (3,))
        local = np.ascontiguousarray(to_light(p, self.frame))
        rows = np.empty(len(self.luxels.rows), np.uint64)
        if self.distant:  # the orthographic screen of a light at infinity: s(x) = (a, b) (§14)
            screen = local[:2].copy()
        else:
            screen = local[:2] / local[2] if local[2] > 0 else np.full(2, np.nan)
        if self.grid is not None:
            g = self.grid
            record = np.full(len(g.tri) + 1, -1, np.int64)
            stats = np.zeros((1, ho.N_STATS), np.int64)
            rows2 = rows[None]
            grid_points_visibility(0, 1, local[None], g, rows2, stats, record, np.zeros((0, 3)))
            stats = stats[0]
            tested = record[:np.argmax(record < 0)]
            hid = tested[-1:] if not rows.any() and local[2] > 0 else tested[:0]
            z = np.zeros(0, np.int64)
            index = g.tri_index
            extra = dict(nodes=np.zeros((0, 2), np.int64), clusters=z, cluster_hid=np.zeros(0, bool),
                         cluster_triangles=[], cluster_outlines=[], tested=index[tested],
                         tested_polygons=[self._grid_image(t, local) for t in tested],
                         regions=np.zeros((0, 2), np.int64), neighbourhood=(-1, -1, -1, -1))
            cand, scan, cover, polys, sizes = tested, z, hid, np.zeros((0, MAX_POLY, 2)), z
            nc, ns, nv = len(tested), 0, len(hid)
        elif self.engine == "clusters":
            h = self.hierarchy
            trace = ho.new_trace(h.n_nodes, len(h.plane))
            stats = np.zeros(ho.N_STATS, np.int64)
            ho.trace_visibility(local, *self.kernel_args, rows, stats, trace)
            nn, nc, ns, nv, nk, nt = (int(x) for x in trace.counts)
            clusters = trace.clusters[:nk].copy()
            index = h.tri_index
            extra = dict(
                nodes=trace.nodes[:nn].copy(), clusters=clusters, cluster_hid=trace.cluster_hid[:nk].astype(bool),
                cluster_triangles=[index[h.span[k, 0]:h.span[k, 1]] for k in clusters],
                cluster_outlines=[self._outline(k, local) for k in clusters], tested=index[trace.tested[:nt]],
                tested_polygons=[self._image(t, local) for t in trace.tested[:nt]],
                regions=np.zeros((0, 2), np.int64), neighbourhood=(-1, -1, -1, -1))
            cand, scan, cover, polys, sizes = trace.candidates, trace.scanned, trace.covering, trace.polygons, \
                trace.sizes
        else:
            lb = self.buffer
            index = lb.tri_index
            n_tri, n_reg = len(lb.tri), lb.resolution ** 2
            trace = (np.zeros((n_reg, 2), np.int64), np.zeros(n_tri, np.int64), np.zeros(n_tri, np.int64),
                     np.zeros(n_tri, np.int64), np.zeros((n_tri, MAX_POLY, 2)), np.zeros(n_tri, np.int64),
                     np.full(8, -1, np.int64))
            trace[6][:4] = 0
            stats = np.zeros(3, np.int64)
            trace_point(local, *self.kernel_args, rows, stats, trace)
            regions, cand, scan, cover, polys, sizes, counts = trace
            nr, nc, ns, nv = (int(x) for x in counts[:4])
            extra = dict(regions=regions[:nr].copy(), neighbourhood=tuple(int(x) for x in counts[4:8]))
        occ = self.occlusion_from_rows(rows[None])[0]
        polygons = [polys[k, :sizes[k]].copy() for k in range(ns)]
        if self.distant:
            # from the plane d = 0 of the point's virtual light to tangent coordinates: τ = (q - (a_p, b_p)) / d_p
            virtual = _virtual_luxels(self.light.luxel_offsets(), local)
            polygons, extra["tested_polygons"], extra["cluster_outlines"] = (
                [_to_tangent(q, local) for q in group] for group in
                (polygons, extra["tested_polygons"], extra["cluster_outlines"]))
            extra["virtual_luxels"] = virtual
        return Explanation(
            point=p, screen=screen, engine=self.engine, stats=stats.copy(),
            candidates=index[cand[:nc]], scanned=index[scan[:ns]],
            covering=index[cover[:nv]], polygons=polygons,
            visible=rows_to_bool(rows[None], self.light.mask)[0], occlusion=float(occ), **extra)

    def _image(self, record, local):
        """(m, 2) light-plane image, from light-local ``local``, of leaf record ``record`` (the projection of
        §5, clipped to the luxels' rectangle; for drawing a triangle the walk tested against segments)."""
        h = self.hierarchy
        return self._project(h.vert[h.corner[record]], local)

    def _grid_image(self, t, local):
        """(m, 2) light-plane image, from light-local ``local``, of the direction grid's triangle ``t``."""
        r = self.grid.tri[t]
        return self._project(np.array([r[0:3], r[0:3] + r[3:6], r[0:3] + r[6:9]]), local)

    def _project(self, v, local):
        """(m, 2) image of light-local triangle ``v`` (3, 3) projected from ``local``, clipped (§5); for a
        distant light onto the plane d = 0, clipped to the point's virtual light (§14)."""
        buf, px, py = np.empty((6, MAX_POLY)), np.empty(MAX_POLY), np.empty(MAX_POLY)
        clip = self.luxels.clip
        if self.distant:
            pa, pb, dp = local
            clip = np.array([pa + dp * clip[0], pa + dp * clip[1], pb + dp * clip[2], pb + dp * clip[3]])
        m = project_vertices(*v.ravel(), *local, clip, self.tolerances.near, buf, px, py)
        return np.column_stack([px[:m], py[:m]])

    def _outline(self, node, local):
        """(E, 2, 2) light-plane images, from light-local ``local``, of a cluster's boundary edges."""
        h = self.hierarchy
        pa, pb, dp = local
        k = h.cluster[node]
        v = h.vert[h.edges[h.edge_offsets[k]:h.edge_offsets[k + 1]]]  # (E, 2, 3)
        w = dp - v[..., 2]
        return np.stack([(v[..., 0] * dp - pa * v[..., 2]) / w, (v[..., 1] * dp - pb * v[..., 2]) / w], -1)

    def reference_visible(self, points: ArrayLike, progress: Callable[[int], object] | None = None
                          ) -> np.ndarray:
        """(N, L) bool luxel visibility by brute force (every triangle, every luxel).

        Parameters
        ----------
        points : (N, 3) array_like of float
            World points, taken as given.
        progress : callable, optional
            ``progress(k)`` is called after each chunk of ``k`` points.

        Returns
        -------
        (N, L) bool ndarray
            Whether each point sees each luxel, in ``light.luxel_positions()`` order.

        Raises
        ------
        SceneError
            When ``points`` is not an (N, 3) array of finite numbers.
        """
        pts = _points(points, self.scene.source)
        lux = self.light.luxel_directions() if self.distant else self.light.luxel_positions()
        out = np.empty((len(pts), len(lux)), bool)
        chunk = max(1, config.POINT_CHUNK // 16)
        for s in range(0, len(pts), chunk):
            e = min(s + chunk, len(pts))
            if self.distant:  # rays along the luxels' directions with no far end
                reference_ray_visibility(pts[s:e], lux, self.tris_world, out[s:e])
            else:
                reference_visibility(pts[s:e], lux, self.tris_world, self.frame.center, self.frame.w, out[s:e])
            if progress is not None:
                progress(e - s)
        return out

    def occlusion_from_visible(self, visible: np.ndarray) -> np.ndarray:
        """(N, L) bool -> (N,) float64 occlusion, summed in luxel order (same as the kernel).

        Parameters
        ----------
        visible : (N, L) bool ndarray
            Luxel visibility, one column per luxel (:meth:`visible`, :meth:`reference_visible`).

        Returns
        -------
        (N,) float64 ndarray
            Occlusion in [0, 1], weighted by the luxels' intensities when the light has any.

        Raises
        ------
        SceneError
            When ``visible`` is not an (N, L) bool array for this light.
        """
        n_lux = self.light.n_luxels
        if not isinstance(visible, np.ndarray) or visible.dtype != bool or visible.ndim != 2 \
                or visible.shape[1] != n_lux:
            raise SceneError("ShadowSetup.occlusion_from_visible", "visible",
                             f"expected an (N, {n_lux}) bool array (one column per luxel), got {describe(visible)}")
        w = self.light.luxel_weights()
        if self.light.weight_grid() is None:
            return 1.0 - visible.sum(axis=1) / visible.shape[1]
        s = np.zeros(len(visible))
        for k in range(visible.shape[1]):  # sequential, like occlusion_from_rows
            s += np.where(visible[:, k], w[k], 0.0)
        total = 0.0
        for x in w:
            total += x
        return 1.0 - s / total


def _virtual_luxels(tau, local):
    """(L, 2) where the rays from light-local ``local = (a_p, b_p, d_p)`` along tangent coordinates ``tau``
    (L, 2) reach the plane d = 0: ``(a_p, b_p) + d_p τ``, the per-point finite light of a distant light (§14)."""
    return local[:2] + local[2] * np.asarray(tau, float)


def _to_tangent(q, local):
    """Points ``q`` (..., 2) on the plane d = 0 seen from ``local`` -> tangent coordinates ``(q - (a_p, b_p)) / d_p``
    (the inverse of :func:`_virtual_luxels`)."""
    return (np.asarray(q, float) - local[:2]) / local[2]


#: the last few cluster topologies built, newest last: (caster meshes, key, Topology)
_TOPOLOGIES = []
_TOPOLOGIES_KEPT = 2


def scene_topology(scene: Scene) -> Topology:
    """The scene's light-independent cluster tree (:func:`.engine.hierarchy.build_topology`), built once.

    Kept for the last few sets of caster meshes, keyed by the mesh objects and
    their vertex and face arrays, so every light of a scene, every ShadowSetup
    and every scene made from the same meshes (a plan, a GUI variant with other
    lights) shares one build.  Meshes are treated as immutable: a mesh whose
    arrays are modified in place must be replaced by a new Mesh.

    Parameters
    ----------
    scene : Scene
        Its shadow-casting meshes are clustered.

    Returns
    -------
    Topology
        The cluster tree (:mod:`lightbuffer_viz.engine.hierarchy`).
    """
    casters = [m for m in scene.meshes if m.casts_shadows and m.n_faces]
    key = (scene.size,) + tuple((id(m), id(m.vertices), id(m.faces)) for m in casters)  # size: the tolerances
    for kept, k, top in _TOPOLOGIES:
        if k == key:
            return top
    top = build_topology(*scene.caster_mesh(), scene.size, config.DEGENERATE_AREA)
    _TOPOLOGIES.append((casters, key, top))  # holding the meshes keeps their ids from being reused
    del _TOPOLOGIES[:-_TOPOLOGIES_KEPT]
    return top


@dataclass
class Explanation:
    """One point's walk through an engine (:meth:`ShadowSetup.explain`).

    Parameters
    ----------
    point : (3,) float64
        The world point.
    screen : (2,) float64
        Its position on the light's screen ``(a/d, b/d)`` (NaN behind the light; ``(a, b)`` for a distant light).
    regions : (R, 2) int64
        ``(ix, iy)`` of the lb-regions whose lists were walked (light buffer; empty for clusters).
    neighbourhood : tuple
        ``(ix0, ix1, iy0, iy1)``: the neighbourhood bound's region range
        (-1s when the point needs no walk, and for the clusters engine).
    candidates, scanned, covering : (N,) int64
        Caster triangles examined one by one (the light buffer's candidates,
        the hierarchy's leaf triangles); of those, projected and
        scan-converted; the ones that hid at least one luxel still visible then
        (projected or ``tested``).
    polygons : list of (m, 2) float64
        The projections of ``scanned`` from the point onto the light plane
        (``x, y`` along the light's ``u, v``, scene units), same order; for
        a triangle of a small convex solid (a building's box) the clusters
        engine scan-converts the solid's whole image at once, the convex hull
        of its vertices' images, and lists that polygon under it (its other
        triangles are then not projected; docs/design.md §9).
    visible : (L,) bool
        Luxel visibility in luxel order.
    occlusion : float
        The point's occlusion in [0, 1].
    engine : str
        ``"clusters"`` or ``"lightbuffer"``.
    stats : (6,) or (3,) int64
        The kernel's counters for this point (see :meth:`ShadowSetup.rows`).
    nodes : (K, 2) int64
        Clusters engine: every node visited, in order, and what was done with
        it (``engine.hierarchy_occlusion.NODE_*``; names in ``NODE_OUTCOMES``).
    clusters : (C,) int64
        Nodes filled as one polygon by their boundary's winding number.
    cluster_hid : (C,) bool
        Whether each fill hid a luxel still visible then.
    cluster_triangles : list of (n,) int64
        Caster triangles of each filled cluster.
    cluster_outlines : list of (E, 2, 2) float64
        Each filled cluster's boundary edges projected onto the light plane
        (the polygon whose nonzero winding number was filled).
    tested : (M,) int64
        Clusters engine: leaf triangles tested, as the brute-force reference
        tests them, against the segments to the few luxels still visible that
        they could hide (the last ``RAY_TEST`` of all, or at most ``LEAF_RAYS``
        in their leaf's footprint) instead of being projected.
    tested_polygons : list of (m, 2) float64
        The images of ``tested`` on the light plane (as ``polygons``; made
        for drawing, the walk itself does not project them).
    virtual_luxels : (L, 2) float64 or None
        A distant light (docs/design.md §14): where each luxel's ray from the
        point reaches the frame's plane ``d = 0``, ``(a_p, b_p) + d_p τ``
        (scene units, luxel order): the finite light the walk saw.  Its
        ``polygons``, ``tested_polygons`` and ``cluster_outlines`` are then in
        the light's tangent coordinates ``τ`` (where its luxels are), and
        ``screen`` is the orthographic screen position ``(a, b)``.  None for
        a finite light.
    """

    point: np.ndarray
    screen: np.ndarray
    regions: np.ndarray
    neighbourhood: tuple
    candidates: np.ndarray
    scanned: np.ndarray
    covering: np.ndarray
    polygons: list
    visible: np.ndarray
    occlusion: float
    engine: str = "lightbuffer"
    stats: np.ndarray = None
    nodes: np.ndarray = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    clusters: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    cluster_hid: np.ndarray = field(default_factory=lambda: np.zeros(0, bool))
    cluster_triangles: list = field(default_factory=list)
    cluster_outlines: list = field(default_factory=list)
    tested: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    tested_polygons: list = field(default_factory=list)
    virtual_luxels: np.ndarray | None = None

    @property
    def hiding(self) -> np.ndarray:
        """(n,) int64 caster triangles that hid a luxel: covering leaf triangles and the hiding clusters'."""
        parts = [self.covering] + [t for t, hid in zip(self.cluster_triangles, self.cluster_hid) if hid]
        return np.unique(np.concatenate(parts)).astype(np.int64) if parts else self.covering


def occlusion(scene: Scene, points: ArrayLike, light: int | str = 0, method: str = "clusters",
              lb_resolution: int = config.DEFAULT_LB_RESOLUTION) -> np.ndarray:
    """Fraction of ``light`` hidden from each point.

    Parameters
    ----------
    scene : Scene
        The scene whose meshes cast the shadows.
    points : (N, 3) array_like of float, or (N, 3) dask.array.Array
        World points, taken as given (offset receivers along their normals).  A dask array gives a lazy
        result chunked like it (:mod:`lightbuffer_viz.cluster`): the light is prepared here once and sent to
        each worker once; computed, it equals the local call bit for bit.
    light : int or str, default 0
        Light index or name.
    method : {"clusters", "lightbuffer", "reference"}, default "clusters"
        The cluster hierarchy (default; fast on any mesh), the paper's light
        buffer, or brute force (the oracle); all equal except at ties.
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B`` of the light buffer, 1..256 (no effect on the result).

    Returns
    -------
    (N,) float64 ndarray, or (N,) dask.array.Array
        In [0, 1]: 0 lit, 1 umbra.  Points on or behind the light's
        plane get 1 (the light emits forward only).  Lazy for dask points.

    Raises
    ------
    SceneError
        For an unknown ``method`` or light, or ``points`` that are not an (N, 3) array of finite numbers.

    Examples
    --------
    >>> import lightbuffer_viz as lb
    >>> from lightbuffer_viz.scene.primitives import plane
    >>> light = lb.AreaLight.disk((0, 0, 10), (0, 0, 0), 1.0, luxels=8)
    >>> scene = lb.Scene([plane(center=(0, 0, 5), size=(20, 20))], [light])
    >>> lb.occlusion(scene, [[0, 0, 0], [0, 0, 6]]).tolist()
    [1.0, 0.0]
    """
    _method(method, scene)
    setup = ShadowSetup(scene, light, lb_resolution, engine="clusters" if method == "reference" else method)
    if _is_dask(points):
        from .cluster import lazy_occlusion

        return lazy_occlusion(setup, points, method)
    return _local_occlusion(setup, points, method)


def _local_occlusion(setup, points, method):
    """:func:`occlusion` of array-like ``points`` with a built ``setup`` (also each block of a dask array)."""
    if method == "reference":  # streamed like the engines: (N, L) visibility per run only
        pts = _points(points, setup.scene.source)
        out = np.empty(len(pts))
        for s in range(0, len(pts), config.STREAM_POINTS // 16):
            e = min(s + config.STREAM_POINTS // 16, len(pts))
            out[s:e] = setup.occlusion_from_visible(setup.reference_visible(pts[s:e]))
        return out
    return setup.occlusion(points)


def _local_visible(setup, points, method):
    """:func:`visible_luxels` of array-like ``points`` with a built ``setup`` (also each block of a dask array)."""
    return setup.reference_visible(points) if method == "reference" else setup.visible(points)


def _is_dask(points):
    """Whether ``points`` is a dask array (without importing dask for plain arrays)."""
    return type(points).__module__.startswith("dask.") and hasattr(points, "map_blocks")


def visible_luxels(scene: Scene, points: ArrayLike, light: int | str = 0, method: str = "clusters",
                   lb_resolution: int = config.DEFAULT_LB_RESOLUTION) -> np.ndarray:
    """(N, L) bool: which luxels of ``light`` each point sees, in ``light.luxel_positions()`` order.

    Parameters
    ----------
    scene : Scene
        The scene whose meshes cast the shadows.
    points : (N, 3) array_like of float, or (N, 3) dask.array.Array
        World points, taken as given (offset receivers along their normals); a dask array gives a lazy
        result, as in :func:`occlusion`.
    light : int or str, default 0
        Light index or name.
    method : {"clusters", "lightbuffer", "reference"}, default "clusters"
        As in :func:`occlusion`.
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B`` of the light buffer, 1..256 (no effect on the result).

    Returns
    -------
    (N, L) bool ndarray, or (N, L) dask.array.Array
        True where the point sees the luxel (lazy for dask points, chunked like them along N).

    Raises
    ------
    SceneError
        For an unknown ``method`` or light, or ``points`` that are not an (N, 3) array of finite numbers.
    """
    _method(method, scene)
    setup = ShadowSetup(scene, light, lb_resolution, engine="clusters" if method == "reference" else method)
    if _is_dask(points):
        from .cluster import lazy_visible

        return lazy_visible(setup, points, method)
    return _local_visible(setup, points, method)


def occlusion_state(occ: ArrayLike) -> np.ndarray:
    """(N,) occlusion in [0, 1] -> (N,) int8 state: 0 lit (occ == 0), 1 penumbra, 2 umbra (occ == 1).

    NaN, infinite or out-of-range values are refused (a NaN is no state).

    Parameters
    ----------
    occ : array_like of float
        Occlusion values in [0, 1], any shape.

    Returns
    -------
    int8 ndarray
        The state of each value, same shape as ``occ``.

    Raises
    ------
    SceneError
        For NaN, infinite or out-of-range values.
    """
    occ = real_array(occ, "occlusion_state", "occ", (None,) * np.ndim(occ))
    bad = (occ < 0.0) | (occ > 1.0)
    if bad.any():
        raise SceneError("occlusion_state", "occ", f"{int(bad.sum())} value(s) outside [0, 1], e.g. "
                         f"{float(occ[bad].flat[0])!r}; occlusion is a fraction of the light")
    return np.where(occ <= 0.0, 0, np.where(occ >= 1.0, 2, 1)).astype(np.int8)


def warmup(engines: Sequence[str] = ENGINES, reference: bool = True) -> float:
    """Compile (or load from cache) the kernels of ``engines`` (and the brute-force reference) on a tiny scene.

    Patterns and weights are runtime values of one specialisation, so one light compiles every path.

    Parameters
    ----------
    engines : sequence of str, default ``ENGINES``
        The engines to compile (``"clusters"``, ``"lightbuffer"``).
    reference : bool, default True
        Also compile the brute-force reference.

    Returns
    -------
    float
        The seconds it took.
    """
    from .scene import AreaLight, Scene
    from .scene.primitives import plane

    t0 = time.perf_counter()
    light = AreaLight.disk((0, 0, 4), (0, 0, 0), 0.5, luxels=4)
    scene = Scene([plane(center=(0, 0, 1), size=(1, 1))], [light])
    pts = np.array([[0.0, 0, 0], [0.3, 0, 0]])
    for engine in engines:
        ShadowSetup(scene, 0, 2, engine=engine).occlusion(pts)
    if reference:
        ShadowSetup(scene, 0, 2, engine=engines[0] if engines else "clusters").reference_visible(pts)
    return time.perf_counter() - t0


def _points(points, source):
    pts = real_array(points, source, "points", (None, 3))
    return np.ascontiguousarray(pts)


def _method(method, scene):
    if method not in METHODS:
        raise SceneError(scene.source, "method", f"must be one of {', '.join(map(repr, METHODS))}; got {method!r}")
