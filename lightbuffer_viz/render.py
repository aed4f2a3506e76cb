"""Soft-shadow images: scene + settings -> depth buffer -> adaptive occlusion -> Phong -> sRGB.

The paper's two passes (§4): first the eye depth buffer and one light
buffer per light; then, per light, occlusion by adaptive strips
(:mod:`.engine.adaptive`) and, per pixel, Phong shading with
``attenuation x (1 - occlusion) x (diffuse + specular)`` summed over the
lights plus ambient (:mod:`.engine.shading`).  The image is computed in
linear RGB and encoded to sRGB once, at the end; with supersampling ``K``
everything runs at ``K`` times the resolution and is box-filtered in linear
light.

Shaded points are the depth buffer's exact ray hits, offset along the
normal turned toward the eye by the mesh's own receiver offset
(:func:`.scene.scene.receiver_offset`; the visible side of a two-sided surface is the one shaded).  Where
the triangle came from a B-spline patch (a mesh with ``uv``), the normal is
the patch's exact one at the pixel's ``(u, v)`` — the vertices' ``(u, v)``
interpolated with the depth buffer's barycentrics — as in the paper's Phong
shading.  The adaptive interpolation treats as separate surfaces the meshes
(each patch of a mesh its own surface) and, per light, the sides of each
surface that face toward and away from the light.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from . import memory
from .api import DISTANT_ONLY, ShadowSetup, occlusion_state, warmup
from .cluster import current as current_session, run_bands
from .colour import box_downsample, ciede2000, light_rgb
from .engine.adaptive import PASS_NAMES, SKIPPED, adaptive_occlusion, distant_surface_labels, surface_labels
from .engine.depth_buffer import render_depth_buffer
from .engine.shading import ATT_DISTANT, ATT_INVERSE_SQUARE, ATT_NONE, ATT_SPOT, encode_srgb8, shade
from .errors import EngineError, SceneError
from .plan import make_plan
from .scene.scene import Camera, default_camera
from .scene.variants import scene_with_luxels
from .settings import RenderSettings
from .stages import (RENDER_STAGES, STAGE_DEPTH_BUFFER, STAGE_JIT, STAGE_LIGHT_BUFFERS, STAGE_OCCLUSION,
                     STAGE_PLAN, STAGE_SHADING, STAGE_SRGB, Stages, seconds_after_jit)

if TYPE_CHECKING:
    from collections.abc import Callable

    from .engine.depth_buffer import DepthBuffer
    from .plan import Plan
    from .scene.scene import Scene

ATTENUATION = {"none": ATT_NONE, "inverse_square": ATT_INVERSE_SQUARE, "spot": ATT_SPOT}


@dataclass
class RenderResult:
    """A rendered image and everything behind it.

    Parameters
    ----------
    image : (H, W, 3) uint8 ndarray
        sRGB image at the camera's resolution.
    linear : (H, W, 3) float64 ndarray
        The same in linear RGB.
    occlusion, state, passes : (K, H*s, W*s) ndarray
        Per light, at the supersampled resolution: occlusion (float64),
        state (int8: 0 lit, 1 penumbra, 2 umbra) and the adaptive pass of each
        pixel (int8, :data:`PASS_NAMES`).
    surface : (H*s, W*s) int32 ndarray
        Mesh index seen at each pixel, -1 background.
    points : (H*s, W*s, 3) float64 ndarray
        The shaded point of each pixel (the hit offset toward the eye).
    evaluations : list of int
        Exact occlusion evaluations per light.
    timings : dict
        Seconds per stage.
    settings : RenderSettings
        The settings the render used (validated).
    scene_name : str, default ""
        The scene's name.
    light_names : list of str
        The name of each light, in order.
    counters : list of dict
        Per light: exact ``evaluations``, ``candidates`` examined by them,
        pixels ``skipped_unlit``, ``luxels`` tested, ``light_buffer_triangles``.
    plan : Plan, optional
        What the render computed and why.
    """

    image: np.ndarray
    linear: np.ndarray
    occlusion: np.ndarray
    state: np.ndarray
    passes: np.ndarray
    surface: np.ndarray
    points: np.ndarray
    evaluations: list
    timings: dict
    settings: RenderSettings
    scene_name: str = ""
    light_names: list = field(default_factory=list)
    counters: list = field(default_factory=list)
    plan: object = None

    def __repr__(self):
        h, w = self.image.shape[:2]
        total = seconds_after_jit(self.timings)
        shaded = int((self.surface >= 0).sum())
        return (f"RenderResult: {w} x {h} pixels, {len(self.occlusion)} light(s), {self.n_exact:,} exact evaluations "
                f"over {shaded:,} shaded samples, {total:.3f} s after JIT")

    @property
    def n_exact(self) -> int:
        """Exact occlusion evaluations over all lights (the sum of ``evaluations``)."""
        return int(sum(self.evaluations))

    def arrays(self) -> dict[str, np.ndarray]:
        """Named arrays for ``.npz`` export.

        Returns
        -------
        dict of str to ndarray
            ``image``, ``surface``, and per light ``k`` ``occlusion_<k>``, ``state_<k>`` and ``passes_<k>``.
        """
        out = {"image": self.image, "surface": self.surface}
        for k in range(len(self.occlusion)):
            out[f"occlusion_{k}"] = self.occlusion[k]
            out[f"state_{k}"] = self.state[k]
            out[f"passes_{k}"] = self.passes[k]
        return out


#: the adaptive kernel runs on bands of about this many rows (whole strips), so a render reports
#: progress and can be stopped between bands; the result is the same as in one call (tested)
BAND_ROWS = 128


def row_bands(h: int, step: int, band_rows: int | None = None) -> list[tuple[int, int]]:
    """The bands of rows ``(a, b)`` (inclusive) the adaptive kernel runs on, here and on a cluster.

    Parameters
    ----------
    h : int
        Image rows.
    step : int
        The strip height ``S``; bands are whole strips.
    band_rows : int, optional
        Rows per band, rounded up to whole strips (default :data:`BAND_ROWS`; 0: one band).

    Returns
    -------
    list of (int, int)
        Each band's first and last row; a band's last row is the next band's first.
    """
    band = h if band_rows == 0 else step * max(1, -(-(BAND_ROWS if band_rows is None else band_rows) // step))
    return [(a, min(a + band, h - 1)) for a in range(0, max(1, h - 1), band)]


def band_task(shared: tuple, a: int, b: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """One band of rows, ``a`` to ``b``, of the adaptive kernel, computed whole (its first row too): a cluster's task.

    Parameters
    ----------
    shared : tuple
        ``(points, frame, labels, step, hier, lux, tol, weights, weighted)`` as :func:`render` passes them to
        :func:`~lightbuffer_viz.engine.adaptive.adaptive_occlusion` (sent to each worker once).
    a, b : int
        The band's first and last rows.

    Returns
    -------
    occ, passes, evaluations : ndarray
        Rows ``a .. b`` of the occlusion, passes and per-row evaluations.
    """
    points, frame, labels, step, hier, lux, tol, weights, weighted = shared
    h, w = labels.shape
    occ, passes, ev = np.zeros((h, w)), np.zeros((h, w), np.int8), np.zeros((h, 2), np.int64)
    adaptive_occlusion(points, frame, labels, step, hier, lux, tol, weights, weighted, occ, passes, ev, a, b, False)
    return occ[a:b + 1].copy(), passes[a:b + 1].copy(), ev[a:b + 1].copy()


def render(scene: Scene, settings: RenderSettings | None = None, log: Callable[[str], object] | None = None,
           plan: Plan | None = None, skip_unlit: bool | None = None,
           progress: Callable[[float, str], object] | None = None, band_rows: int | None = None) -> RenderResult:
    """Render ``scene`` with soft shadows.

    Parameters
    ----------
    scene : Scene
        The scene; it needs at least one light, and a camera unless the default
        (:func:`default_camera`) will do.
    settings : RenderSettings, optional
        What to compute (default ``RenderSettings()``).
    log : callable, optional
        Receives one line per stage.
    plan : Plan, optional
        What to compute (default: :func:`lightbuffer_viz.plan.make_plan`);
        hard-path lights are reduced to one luxel, and points unlit by a
        light get no occlusion work where the plan's ``skip_unlit`` says so.
    skip_unlit : bool, optional
        Overrides the plan's ``skip_unlit`` (kept for earlier callers; the
        result's plan records what was done).  Skipped points, which a light
        cannot light (behind it, facing away), are given occlusion 1: the
        image is the same either way.
    progress : callable, optional
        ``progress(fraction, stage)`` after each stage (fraction of the
        render done, 0..1).  An exception it raises stops the render there
        (the GUI cancels this way), also between bands of rows.  Inside a
        :func:`lightbuffer_viz.cluster.scheduler` block the bands of rows
        (:func:`row_bands`) run on the cluster and progress is told as each comes back;
        the result is the same.
    band_rows : int, optional
        Rows per band of the adaptive kernel, rounded up to whole strips
        (default :data:`BAND_ROWS`; 0 = the whole image in one call).

    Returns
    -------
    RenderResult
        ``timings`` has every stage of :data:`~lightbuffer_viz.stages.RENDER_STAGES`.  The light
        buffers of a plan made here are those the plan measured (built once, timed as light buffers).

    Raises
    ------
    SceneError
        When the scene has no light, or for invalid settings.
    EngineError
        When the render's pixels and triangles would not fit in memory, or the scene has a distant light and
        ``settings.engine`` is ``"lightbuffer"`` (distant lights run on the clusters engine).

    Notes
    -----
    A distant light (:meth:`~lightbuffer_viz.scene.light.AreaLight.distant`; docs/design.md §14) renders
    through the same strips and engine as a finite one: its occlusion is exact at every computed pixel, and
    it shades as parallel light of irradiance ``power`` x colour along its centre direction
    (:data:`~lightbuffer_viz.engine.shading.ATT_DISTANT`: no fall-off, nothing behind it).
    """
    settings = (settings or RenderSettings()).validated(scene.source)
    if not scene.lights:
        raise SceneError(scene.source, "lights", "rendering needs at least one light")
    check_distant_lights(scene, settings.engine)
    stages = Stages(RENDER_STAGES)
    tell = progress or (lambda fraction, stage: None)
    with stages(STAGE_JIT):
        warmup_render(scene)
    if settings.luxels is not None:
        scene = scene_with_luxels(scene, settings.luxels)
    setups = {}  # light index -> ShadowSetup, from the plan made here
    with stages(STAGE_PLAN):
        if plan is None:
            plan = make_plan(scene, settings, sample=500, setups=setups, stages=stages)
        if skip_unlit is not None and bool(skip_unlit) != plan.skip_unlit:
            plan = dataclasses.replace(plan, skip_unlit=bool(skip_unlit))
        scene = plan.apply(scene)
    tell(0.05, STAGE_PLAN)
    cam = scene.camera or default_camera(scene)
    k = settings.supersample
    w, h = cam.width * k, cam.height * k
    memory.require(w * h * (memory.BYTES_PER_PIXEL + len(scene.lights) * memory.BYTES_PER_PIXEL_LIGHT)
                   + scene.n_triangles * memory.BYTES_PER_TRIANGLE,
                   f"a render of {cam.width} x {cam.height} pixels (supersample {k}: {w * h:,} samples) and "
                   f"{scene.n_triangles:,} triangles", "lower camera.width / camera.height or --supersample")

    with stages(STAGE_DEPTH_BUFFER):
        tris = np.concatenate([m.triangles() for m in scene.meshes])
        vnorm = np.concatenate([m.vertex_normals()[m.faces] for m in scene.meshes])
        tri_surface = np.concatenate([np.full(m.n_faces, i, np.int32) for i, m in enumerate(scene.meshes)])
        db = render_depth_buffer(np.asarray(cam.eye, float), np.asarray(cam.look_at, float),
                                 np.asarray(cam.up, float), float(cam.fov), w, h, tris, vnorm, tri_surface)
        normal, tri_label = patch_normals(scene, db)
    tell(0.15, STAGE_DEPTH_BUFFER)

    eye = np.asarray(cam.eye, float)
    hit = db.surface >= 0
    n = normal.copy()
    back = np.einsum("hwc,hwc->hw", n, eye - db.position) < 0  # the back face is seen
    n[back] *= -1.0
    lift = np.append(scene.receiver_offsets(), 0.0)[db.surface]  # each surface's own (background: -1 -> 0)
    position = db.position
    if settings.terminator == "smooth":
        position = smooth_positions(db, tris, vnorm, eye)
    points = position + lift[..., None] * n
    receives = np.array([m.receives_shadows for m in scene.meshes] + [False])  # [-1] -> background
    # surfaces for the interpolation: the mesh and which of its faces is seen
    label = tri_label[np.where(hit, db.tri, 0)] if len(tri_label) else db.surface
    surf_rx = np.where(hit & receives[db.surface], 2 * label + back, -1).astype(np.int32)
    n_shaded = int(np.count_nonzero(surf_rx >= 0))

    n_lights = len(scene.lights)
    occ = np.zeros((n_lights, h, w))
    passes = np.zeros((n_lights, h, w), np.int8)
    evaluations, counters = [], []
    labels = np.empty((h, w), np.int32)
    for li in range(n_lights):
        with stages(STAGE_LIGHT_BUFFERS):
            setup = setups.get(li)
            if setup is None or setup.engine != settings.engine:
                setup = ShadowSetup(scene, li, settings.lb_resolution, engine=settings.engine)
            f = setup.frame
            frame = np.stack([f.center, f.u, f.v, f.w])
        with stages(STAGE_OCCLUSION):
            # interpolation never crosses a change of surface, of the side seen (front / back face),
            # nor of facing toward this light (the attached-shadow boundary: a thin fin's far side
            # can sit between two lit samples)
            if setup.distant:
                distant_surface_labels(surf_rx, n, -f.w, plan.skip_unlit, labels)
            else:
                surface_labels(surf_rx, n, points, f.center, f.w, plan.skip_unlit, labels)
            ev = np.zeros((h, 2), np.int64)
            if settings.engine == "clusters":
                hier, lux, tol = setup.kernel_args
            else:  # the adaptive kernel's light-buffer specialisation
                hier, lux, tol = setup.buffer, setup.luxels, setup.tolerances
            step = settings.sampling
            bands = row_bands(h, step, band_rows)
            session = current_session()
            if session is None:
                for a, b in bands:
                    adaptive_occlusion(points, frame, labels, step, hier, lux, tol, setup.luxels.weights,
                                       setup.luxels.weighted, occ[li], passes[li], ev, a, b, a > 0)
                    tell(0.15 + 0.75 * (li + (b + 1) / h) / n_lights, f"occlusion of light {li}: {b + 1} of {h} rows")
            else:  # the same bands on the cluster, each computing its first row too (kept from the band before)
                shared = (points, frame, labels, step, hier, lux, tol, setup.luxels.weights, setup.luxels.weighted)
                done = []

                def band_done(k, li=li, done=done):
                    done.append(k)
                    tell(0.15 + 0.75 * (li + len(done) / len(bands)) / n_lights,
                         f"occlusion of light {li}: {len(done)} of {len(bands)} bands")

                for (a, b), (o, p, e) in zip(bands, run_bands(band_task, shared, bands, session, band_done,
                                                              scene.source)):
                    first = a + 1 if a > 0 else a
                    occ[li][first:b + 1], passes[li][first:b + 1], ev[first:b + 1] = \
                        o[first - a:], p[first - a:], e[first - a:]
            skipped = labels == SKIPPED
            occ[li][skipped] = 1.0  # no light of this one reaches them, whatever lies in between
        evaluations.append(int(ev[:, 0].sum()))
        counters.append({"evaluations": evaluations[-1], "candidates": int(ev[:, 1].sum()),
                         "skipped_unlit": int(skipped.sum()), "luxels": setup.light.n_luxels,
                         "light_buffer_triangles": setup.n_triangles})
        if log:
            log(f"light {li} {scene.lights[li].name!r}: {evaluations[-1]:,} exact evaluations "
                f"({100 * evaluations[-1] / max(1, n_shaded):.1f}% of the {n_shaded:,} shaded pixels)")

    with stages(STAGE_SHADING):
        linear = shade_surface(scene, db.position, normal, db.surface, eye, occ)
        if k > 1:
            linear = box_downsample(linear, k)
    tell(0.97, STAGE_SHADING)
    with stages(STAGE_SRGB):
        image = np.empty(linear.shape, np.uint8)
        encode_srgb8(linear, image)
    tell(1.0, STAGE_SRGB)
    return RenderResult(image=image, linear=linear, occlusion=occ, state=occlusion_state(occ).reshape(occ.shape),
                        passes=passes, surface=db.surface, points=points, evaluations=evaluations,
                        timings=stages.seconds, settings=settings, scene_name=scene.name,
                        light_names=[x.name for x in scene.lights], counters=counters, plan=plan)


def check_distant_lights(scene: Scene, engine: str = "clusters") -> None:
    """Refuse what a render cannot do with the scene's distant lights, with one clear message.

    Parameters
    ----------
    scene : Scene
        The scene.
    engine : str, default "clusters"
        The render's engine.

    Raises
    ------
    EngineError
        For a distant light with ``engine="lightbuffer"`` (:data:`~lightbuffer_viz.api.DISTANT_ONLY`).
    SceneError
        For a distant light with an attenuation other than ``"none"`` (one made with
        :func:`dataclasses.replace`; the loader refuses the key): a light at infinity has no distance to fall
        off over and no cone about a position.
    """
    for k, light in enumerate(scene.lights):
        if not light.is_distant:
            continue
        if engine != "clusters":
            raise EngineError(f"light {k} {light.name!r} is distant: " + DISTANT_ONLY)
        if light.attenuation != "none":
            raise SceneError(scene.source, f"lights[{k}].attenuation",
                             f"must be 'none' for a distant light (got {light.attenuation!r}): a light at infinity "
                             "has no distance to fall off over and no spot cone; its irradiance is set by power")


def smooth_positions(db: DepthBuffer, tris: np.ndarray, vnorm: np.ndarray, eye: np.ndarray) -> np.ndarray:
    """The depth buffer's hits, those on curved triangles moved toward the smooth surface.

    Hits on curved triangles (some vertex normal off the face normal) are moved by Hanika's shift toward
    the smooth surface on the side the eye sees.  That side is the triangle's own (its winding, matched
    to its normals), not the interpolated normal's: at a smooth-shaded silhouette that can face away from
    the eye on a triangle seen from the front, and the shift would then push the point into the surface.

    Parameters
    ----------
    db : DepthBuffer
        The eye's depth buffer (:func:`lightbuffer_viz.engine.depth_buffer.render_depth_buffer`).
    tris : (T, 3, 3) float64 ndarray
        The triangles ``db`` was made of (world coordinates).
    vnorm : (T, 3, 3) float64 ndarray
        Their vertex normals.
    eye : (3,) float64 ndarray
        The camera's eye.

    Returns
    -------
    (H, W, 3) float64 ndarray
        The shaded positions (world coordinates).
    """
    from .refine import curved_faces, hanika_shift

    pos = db.position.copy()
    curved = curved_faces(tris, vnorm)
    hit = db.tri >= 0
    sel = hit.copy()
    sel[hit] = curved[db.tri[hit]]
    if not sel.any():
        return pos
    t = db.tri[sel]
    b = db.bary[sel]
    bary = np.stack([1.0 - b[:, 0] - b[:, 1], b[:, 0], b[:, 1]], axis=1)
    fn = np.cross(tris[t, 1] - tris[t, 0], tris[t, 2] - tris[t, 0])  # (unnormalised: only signs are used)
    interp = (bary[:, :, None] * vnorm[t]).sum(1)
    along = np.where((interp * fn).sum(1) < 0, -1.0, 1.0)  # normals against the winding
    seen_back = along * ((eye - db.position[sel]) * fn).sum(1) < 0
    normals = vnorm[t] * np.where(seen_back, -1.0, 1.0)[:, None, None]
    pos[sel] = hanika_shift(db.position[sel], tris[t], normals, bary)
    return pos


def patch_normals(scene: Scene, db: DepthBuffer) -> tuple[np.ndarray, np.ndarray]:
    """Per-pixel normals, exact from ``(u, v)`` on patches, and every triangle's surface label.

    Parameters
    ----------
    scene : Scene
        The scene whose meshes the depth buffer was made of.
    db : DepthBuffer
        Of the triangles of ``scene.meshes`` in order.

    Returns
    -------
    normal : (H, W, 3) float64 ndarray
        ``db.normal``, except at pixels whose triangle belongs to a patch mesh: there the unit
        normal ``S_u x S_v`` of the patch at ``(u, v) = b0 uv0 + b1 uv1 + b2 uv2`` (falling back to
        ``db.normal`` where the patch's tangents are parallel).
    tri_label : (T,) int32 ndarray
        Surface label of each triangle for the interpolation: one per mesh, or one per patch of a
        patch mesh (equal to the mesh index when no mesh has several patches).
    """
    from .engine.bspline import normals_of_many

    labels, next_label = [], 0
    corner_uv, tri_patch, nets = [], [], []
    for m in scene.meshes:
        if m.has_patches:
            labels.append(next_label + m.patch)
            next_label += len(m.patch_nets)
            corner_uv.append(m.uv[m.faces])
            tri_patch.append(m.patch + len(nets))
            nets.extend(m.patch_nets)
        else:
            labels.append(np.full(m.n_faces, next_label, np.int64))
            next_label += 1
            corner_uv.append(np.zeros((m.n_faces, 3, 2)))
            tri_patch.append(np.full(m.n_faces, -1, np.int64))
    tri_label = np.concatenate(labels).astype(np.int32) if labels else np.zeros(0, np.int32)
    if not nets:
        return db.normal, tri_label
    corner_uv, tri_patch = np.concatenate(corner_uv), np.concatenate(tri_patch)
    hit = db.tri >= 0
    tri = np.where(hit, db.tri, 0)
    pix_patch = np.where(hit, tri_patch[tri], -1).reshape(-1)
    b1, b2 = db.bary[..., 0:1], db.bary[..., 1:2]
    cu = corner_uv[tri]  # (H, W, 3, 2)
    uv = ((1.0 - b1 - b2) * cu[..., 0, :] + b1 * cu[..., 1, :] + b2 * cu[..., 2, :]).reshape(-1, 2)
    points = np.ascontiguousarray(np.concatenate([net.reshape(-1, 3) for net in nets]))
    shapes = np.array([net.shape[:2] for net in nets], np.int64)
    starts = np.concatenate([[0], np.cumsum(shapes[:, 0] * shapes[:, 1])[:-1]]).astype(np.int64)
    normal = np.ascontiguousarray(db.normal.reshape(-1, 3).copy())
    normals_of_many(points, starts, shapes, pix_patch, np.ascontiguousarray(uv), normal)
    return normal.reshape(db.normal.shape), tri_label


_WARM = set()


def warmup_render(scene: Scene | None = None) -> float:
    """Compile (or load from the cache) the kernels a render uses, each part once per process.

    The core (depth buffer, labels, adaptive strips, the cluster walk, shading) always; a distant light's
    labels and the exact normals of B-spline patches only when ``scene`` has a distant light or a patch mesh
    (every part when ``scene`` is None): a first run compiles only what its scene calls for.

    Parameters
    ----------
    scene : Scene, optional
        The scene about to be rendered.

    Returns
    -------
    float
        The seconds it took (0.0 when every part needed was warm).
    """
    from .scene import AreaLight, Scene
    from .scene.primitives import plane

    parts = {"core"}
    if scene is None or any(li.is_distant for li in scene.lights):
        parts.add("distant")
    if scene is None or any(m.has_patches for m in scene.meshes):
        parts.add("patches")
    parts -= _WARM
    if not parts:
        return 0.0
    t0 = time.perf_counter()
    if "core" in parts:
        warmup(engines=("clusters",), reference=False)  # a default render uses the cluster engine only
        _WARM.add("core")  # before the tiny render below, which calls render() itself
        cam = Camera(eye=(0, -3, 3), look_at=(0, 0, 0), up=(0, 0, 1), fov=40, width=8, height=8)
        tiny = Scene([plane(size=(2, 2)), plane(center=(0, 0, 0.5), size=(0.5, 0.5))],
                     [AreaLight.disk((0, 0, 4), (0, 0, 0), 0.5, luxels=4)], camera=cam)
        render(tiny, RenderSettings(sampling=2))
    if "distant" in parts:  # a distant light's labels (its occlusion is the same walk, its shading the same kernel)
        distant_surface_labels(np.zeros((1, 1), np.int32), np.zeros((1, 1, 3)), np.array([0.0, 0.0, 1.0]), True,
                               np.empty((1, 1), np.int32))
    if "patches" in parts:  # the exact patch normals
        from .engine.bspline import normals_of_many

        g = np.linspace(0.0, 1.0, 4)
        net = np.stack([*np.meshgrid(g, g, indexing="ij"), np.zeros((4, 4))], -1).reshape(-1, 3)
        normals_of_many(net, np.zeros(1, np.int64), np.array([[4, 4]], np.int64), np.zeros(1, np.int64),
                        np.full((1, 2), 0.5), np.zeros((1, 3)))
    _WARM.update(parts)
    return time.perf_counter() - t0


def shade_surface(scene: Scene, position: np.ndarray, normal: np.ndarray, surface: np.ndarray, eye: np.ndarray,
                  occ: np.ndarray) -> np.ndarray:
    """Linear RGB of surface points under the scene's lights (Phong; :func:`engine.shading.shade`).

    Parameters
    ----------
    scene : Scene
        Supplies the materials, lights, ambient and background.
    position, normal : (H, W, 3) float64 ndarray
        Points and their normals (any side; the side facing ``eye`` is shaded).
    surface : (H, W) int ndarray
        Mesh index of each point, -1 for background.
    eye : (3,) float64 ndarray
        The camera's eye.
    occ : (K, H, W) float64 ndarray
        Occlusion of each light at each point.

    Returns
    -------
    (H, W, 3) float64 ndarray
        Linear RGB.
    """
    names = sorted(scene.materials)
    index = {name: i for i, name in enumerate(names)}
    mats = [scene.materials[name] for name in names]
    kd = np.array([m.diffuse for m in mats], float)
    ks = np.array([m.specular for m in mats], float)
    shin = np.array([m.shininess for m in mats], float)
    mesh_mat = np.array([index[m.material] for m in scene.meshes] + [-1], np.int32)
    material = mesh_mat[surface]  # surface -1 -> last entry -> -1
    lights = scene.lights
    check_distant_lights(scene)
    centers = np.array([x.center for x in lights])  # (a distant light's placeholder: not used)
    ws = np.array([x.w for x in lights])
    rgb = np.array([light_rgb(x.color) for x in lights])
    kinds = np.array([ATT_DISTANT if x.is_distant else ATTENUATION[x.attenuation] for x in lights], np.int64)
    params = np.zeros((len(lights), 3))
    # an inverse-square light has its nominal intensity at the point the camera looks at (the scene's
    # centre without a camera): a far object added to the scene changes no pixel
    target = np.asarray(scene.camera.look_at, float) if scene.camera is not None else scene.center
    for i, x in enumerate(lights):
        if x.attenuation == "inverse_square":
            params[i, 0] = float(np.linalg.norm(target - x.center))
        elif x.attenuation == "spot":
            params[i, 0], params[i, 1] = x.spot_cosines()
    out = np.empty(np.shape(position))
    shade(position, normal, material, eye, kd, ks, shin, centers, ws, rgb, kinds, params, occ,
          np.asarray(scene.ambient, float), np.asarray(scene.background, float), out)
    return out


def compare(result: RenderResult, exact: RenderResult) -> dict[str, float]:
    """Error of ``result`` against the exact render ``exact`` of the same scene and camera.

    Parameters
    ----------
    result : RenderResult
        The render to judge.
    exact : RenderResult
        The exact render (``sampling=1``) of the same scene, camera and supersampling.

    Returns
    -------
    dict
        ``max_occlusion_error`` and ``rms_occlusion_error`` (over shaded pixels, all lights),
        ``state_differs_share`` (share of shaded pixels whose state differs for some light),
        ``lit_umbra_swaps`` (count of lit <-> umbra swaps), and ``de2000_mean``, ``de2000_p95``,
        ``de2000_max`` (mean / 95th percentile / max CIEDE2000 of the two sRGB images).
    """
    shaded = exact.surface >= 0
    err = np.abs(result.occlusion - exact.occlusion)[:, shaded]
    differs = (result.state != exact.state)[:, shaded].any(axis=0)
    swap = ((result.state == 0) & (exact.state == 2)) | ((result.state == 2) & (exact.state == 0))
    de = ciede2000(result.image, exact.image)
    return {
        "max_occlusion_error": float(err.max()) if err.size else 0.0,
        "rms_occlusion_error": float(np.sqrt(np.mean(err ** 2))) if err.size else 0.0,
        "state_differs_share": float(differs.mean()) if differs.size else 0.0,
        "lit_umbra_swaps": int(swap[:, shaded].sum()),
        "de2000_mean": float(de.mean()),
        "de2000_p95": float(np.percentile(de, 95)),
        "de2000_max": float(de.max()),
    }


def pass_counts(result: RenderResult) -> list[dict[str, int]]:
    """Per light: number of pixels produced by each adaptive pass (name -> count).

    Parameters
    ----------
    result : RenderResult
        A render.

    Returns
    -------
    list of dict of str to int
        One dict per light, keyed by the names of :data:`~lightbuffer_viz.engine.adaptive.PASS_NAMES`.
    """
    return [{name: int(np.count_nonzero(p == code)) for code, name in enumerate(PASS_NAMES)} for p in result.passes]
