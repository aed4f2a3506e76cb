"""The one registry of views: what each view is called, what it needs, how its inputs are computed, how it is drawn.

``lbviz view --view NAME`` (:mod:`lightbuffer_viz.cli`) and every tab of the desktop GUI (``apps/gui``) go through
:data:`VIEWS`, an ordered mapping from a view's name to its :class:`ViewSpec`, with the one set of defaults of
:class:`ViewOptions`.  A view is drawn in two steps:

1. ``spec.inputs(scene, options, cache)`` computes what the view draws (a :class:`ViewInputs`): the receivers'
   field as ``lbviz field`` computes it, a render as ``lbviz render`` makes it, the light-buffer engine's
   :class:`~lightbuffer_viz.api.ShadowSetup` and its :class:`~lightbuffer_viz.api.Explanation` of a point, the
   point itself (:func:`penumbra_point` by default).  ``cache`` is a dict the caller may fill with pieces it
   already has (keys :data:`PIECES`: the GUI hands over its worker's field and render) and that keeps the
   pieces computed, for the next view;
2. ``spec.draw(inputs, plotter=None, off_screen=True, window_size=None)`` calls the view function of
   :mod:`lightbuffer_viz.viz`, which only draws what it is given.

The views (``lightbuffer_viz/viz``) compute no occlusion, no field and no render: all of that happens here.

Examples
--------
>>> import lightbuffer_viz as lb
>>> from lightbuffer_viz import views
>>> scene = lb.load_scene("sphere_on_plane")                       # doctest: +SKIP
>>> spec = views.VIEWS["lightbuffer"]
>>> inputs = spec.inputs(scene, views.ViewOptions(light=0), {})    # doctest: +SKIP
>>> plotter = spec.draw(inputs)                                    # doctest: +SKIP
"""

from __future__ import annotations

import dataclasses
from typing import TYPE_CHECKING

import numpy as np

from .errors import ViewError
from .settings import RenderSettings

if TYPE_CHECKING:
    from collections.abc import Callable, Sequence

    import pyvista
    from numpy.typing import ArrayLike

    from .api import Explanation, ShadowSetup
    from .render import RenderResult
    from .scene.light import AreaLight
    from .scene.scene import Scene

#: the pieces a caller may hand to ``inputs`` in its ``cache`` (and that ``inputs`` keeps there): the refined
#: field (``"field"``, as ``lbviz field``), the same field on the flat triangles (``"faceted"``, terminator
#: ``"none"``), the render (``"result"``) and the point of the point views (``"point"``)
PIECES = ("field", "faceted", "result", "point")
#: the exact engine whose walk each point view draws (:class:`~lightbuffer_viz.api.ShadowSetup`'s ``engine``):
#: the light-buffer view draws the paper's lb-regions, so the light buffer's walk; the luxel view the default engine's
VIEW_ENGINES = {"lightbuffer": "lightbuffer", "luxels": "clusters"}


@dataclasses.dataclass(frozen=True)
class ViewOptions:
    """The one set of view defaults, shared by ``lbviz view`` and the GUI.

    Attributes
    ----------
    light : int or str, default 0
        The light the per-light views show (index or name).
    point : (3,) array_like or None, default None
        The receiver point of the point views (``lightbuffer``, ``luxels``); None: :func:`penumbra_point`.
    render : RenderSettings, default ``RenderSettings()``
        The render of the ``sampling`` and ``render`` views, and ``B`` of every light buffer
        (``render.lb_resolution``, default ``config.DEFAULT_LB_RESOLUTION``) the fields and point views use.
    """

    light: int | str = 0
    point: ArrayLike | None = None
    render: RenderSettings = dataclasses.field(default_factory=RenderSettings)

    @property
    def lb_resolution(self) -> int:
        """``B``, lb-regions per side of every light buffer (``render.lb_resolution``)."""
        return self.render.lb_resolution


@dataclasses.dataclass
class ViewInputs:
    """What one view draws, computed by its ``inputs`` (fields unused by a view stay None).

    Attributes
    ----------
    scene : Scene
        The scene.
    light : int
        Index of the light shown.
    field : pyvista.PolyData or None
        The receivers' occlusion field (:func:`lightbuffer_viz.fields.scene_field`).
    faceted : pyvista.PolyData or None
        The same field on the flat triangles (``terminator="none"``), for ``terminator``.
    result : RenderResult or None
        The render (:func:`lightbuffer_viz.render.render`).
    point : (3,) float64 ndarray or None
        The point of the point views.
    setup : ShadowSetup or None
        ``lightbuffer``: the light-buffer engine's setup of the light.
    explanation : Explanation or None
        ``lightbuffer``: ``setup.explain(point)``.
    lights : list of AreaLight or None
        ``luxels``: the light in each of :data:`lightbuffer_viz.viz.luxels_view.PATTERNS`.
    explanations : list of Explanation or None
        ``luxels``: the point's walk for each of ``lights`` (engine ``VIEW_ENGINES["luxels"]``).
    """

    scene: Scene
    light: int
    field: pyvista.PolyData | None = None
    faceted: pyvista.PolyData | None = None
    result: RenderResult | None = None
    point: np.ndarray | None = None
    setup: ShadowSetup | None = None
    explanation: Explanation | None = None
    lights: list[AreaLight] | None = None
    explanations: list[Explanation] | None = None


@dataclasses.dataclass(frozen=True)
class ViewSpec:
    """One view of the registry.

    Attributes
    ----------
    name : str
        Its name: ``lbviz view --view NAME``, ``lbviz gui --view NAME``, the GUI tab's key.
    title : str
        The GUI tab's title.
    description : str
        What it shows (the GUI tab's tool tip).
    needs_field : bool
        It draws the receivers' field (a scene where no mesh receives shadows has none).
    inputs : callable
        ``inputs(scene, options, cache) -> ViewInputs``: computes what the view draws (see the module).
    draw : callable
        ``draw(inputs, plotter=None, off_screen=True, window_size=None) -> pyvista.Plotter``: draws it with the
        view functions of :mod:`lightbuffer_viz.viz` (into ``plotter`` when given, a plotter of ``layout``).
    layout : callable
        ``layout(scene) -> dict``: the subplot layout of the view's plotter (keywords of
        :func:`lightbuffer_viz.viz.common.new_plotter`; the GUI makes its embedded plotter with it).
    """

    name: str
    title: str
    description: str
    needs_field: bool
    inputs: Callable[[Scene, ViewOptions, dict], ViewInputs]
    draw: Callable[..., pyvista.Plotter]
    layout: Callable[[Scene], dict]


# ------------------------------------------------------------------ the pieces
def penumbra_point(scene: Scene, light: int | str = 0, max_edge: float | None = None) -> np.ndarray:
    """A receiver point in the penumbra of ``light`` that shows the engine at work.

    Among the receiver vertices with occlusion in [0.25, 0.75], the one whose
    walk filled the most clusters (ties: occlusion nearest 0.5, then the
    first), so the views that draw one point's explanation have something
    to show; with no fill anywhere (a point light, or nothing to fill), the
    vertex whose occlusion is nearest 0.5.  Receivers are subdivided to
    edges of at most ``max_edge`` (default 1/64 of the scene size) and
    offset along their normals like :func:`lightbuffer_viz.fields.scene_field`;
    the engine computes everything (:class:`lightbuffer_viz.ShadowSetup`).

    Parameters
    ----------
    scene : Scene
        The scene; it needs a receiving mesh.
    light : int or str, default 0
        Light index or name.
    max_edge : float, optional
        Longest edge of the receivers searched (scene units).

    Returns
    -------
    (3,) float64 ndarray
        The world point.

    Raises
    ------
    ViewError
        When the scene has no receiving mesh.
    """
    from .api import ShadowSetup
    from .engine.hierarchy_occlusion import STAT_CLUSTERS
    from .fields import receiver_meshes

    max_edge = scene.size / 64 if max_edge is None else float(max_edge)
    parts = receiver_meshes(scene, max_edge)
    if not parts:
        raise ViewError(f"scene {scene.name!r} has no receiving mesh to pick a point on")
    own = scene.receiver_offsets()
    pts = np.vstack([m.vertices + own[k] * m.vertex_normals() for k, m in parts])
    setup = ShadowSetup(scene, light)
    rows, stats = setup.rows(pts)
    occ = setup.occlusion_from_rows(rows)
    near = np.abs(occ - 0.5)
    mid = np.flatnonzero(near <= 0.25)
    if len(mid) and stats[mid, STAT_CLUSTERS].max() > 0:
        best = mid[np.lexsort((mid, near[mid], -stats[mid, STAT_CLUSTERS]))[0]]
    else:
        best = int(np.argmin(near))
    return pts[best].copy()


def require_curved(field: pyvista.PolyData) -> None:
    """Refuse the ``terminator`` view on a field with no curved receiver: the treatment changes nothing there.

    Parameters
    ----------
    field : pyvista.PolyData
        The receivers' field (point array ``curved``).

    Raises
    ------
    ViewError
        When no vertex of ``field`` is on a curved receiver.
    """
    if not np.asarray(field.point_data["curved"]).any():
        raise ViewError("no receiving mesh of this scene is curved (B-spline patches, or vertex normals off the "
                        "face normals): the shadow-terminator treatment changes nothing here")


#: why the light-buffer view cannot show a distant light (one message: registry, CLI and GUI tab)
DISTANT_LIGHT_BUFFER = ("the light-buffer view is not available for a distant light yet: it draws a finite light's "
                        "window and neighbourhood, and the orthographic light buffer of a light at infinity "
                        "(docs/design.md §14) has no view yet; the luxel view shows the sun seen from the point")


def unavailable(name: str, scene: Scene, light: int | str = 0) -> str | None:
    """Why view ``name`` cannot show ``light`` of ``scene``, or None when it can (as far as known before drawing).

    Parameters
    ----------
    name : str
        A view's name (:func:`view_names`).
    scene : Scene
        The scene.
    light : int or str, default 0
        The light shown.

    Returns
    -------
    str or None
        One sentence (:data:`DISTANT_LIGHT_BUFFER` for the light-buffer view of a distant light).
    """
    if name == "lightbuffer" and scene.light(light).is_distant:
        return DISTANT_LIGHT_BUFFER
    return None


def _light_index(scene, options):
    return scene.lights.index(scene.light(options.light))


def _field(scene, options, cache):
    """The refined field, as ``lbviz field`` computes it with its defaults (kept in ``cache``)."""
    if cache.get("field") is None:
        from .fields import scene_field

        if not scene.receivers():
            raise ViewError(f"scene {scene.name!r}: no mesh receives shadows (receives_shadows = false on all), "
                            "so there is no field to draw")
        cache["field"] = scene_field(scene, options.lb_resolution)[0]
    return cache["field"]


def _result(scene, options, cache):
    """The render with ``options.render``, as ``lbviz render`` makes it (kept in ``cache``)."""
    if cache.get("result") is None:
        from .errors import EngineError
        from .render import render

        try:
            cache["result"] = render(scene, options.render.validated(scene.source))
        except EngineError as e:  # what the renderer does not draw yet (a distant light): one message, the view's
            raise ViewError(f"this view needs a render of the scene: {e}") from None
    return cache["result"]


def _point(scene, options, cache):
    """``options.point``, else the cache's, else :func:`penumbra_point` (kept in ``cache``)."""
    if options.point is not None:
        return np.asarray(options.point, np.float64).reshape(3)
    if cache.get("point") is None:
        cache["point"] = penumbra_point(scene, _light_index(scene, options))
    return np.asarray(cache["point"], np.float64).reshape(3)


# ------------------------------------------------------------------ inputs, per view
def field_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None) -> ViewInputs:
    """Inputs of ``classification`` and ``heatmap``: the refined field of the receivers.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light`` and ``lb_resolution``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`); what is computed is kept there.

    Returns
    -------
    ViewInputs
        ``field`` set.
    """
    cache = {} if cache is None else cache
    return ViewInputs(scene, _light_index(scene, options), field=_field(scene, options, cache))


def terminator_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None) -> ViewInputs:
    """Inputs of ``terminator``: the refined field and the same field on the flat triangles.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light`` and ``lb_resolution``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`); what is computed is kept there.

    Returns
    -------
    ViewInputs
        ``field`` and ``faceted`` set.

    Raises
    ------
    ViewError
        When no receiving mesh is curved (:func:`require_curved`), before the flat-triangle field is computed.
    """
    cache = {} if cache is None else cache
    smooth = _field(scene, options, cache)
    require_curved(smooth)
    if cache.get("faceted") is None:
        from .fields import scene_field

        cache["faceted"] = scene_field(scene, options.lb_resolution, terminator="none")[0]
    return ViewInputs(scene, _light_index(scene, options), field=smooth, faceted=cache["faceted"])


def render_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None) -> ViewInputs:
    """Inputs of ``sampling``: the render.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light`` and ``render``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`); what is computed is kept there.

    Returns
    -------
    ViewInputs
        ``result`` set.
    """
    cache = {} if cache is None else cache
    return ViewInputs(scene, _light_index(scene, options), result=_result(scene, options, cache))


def render_field_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None) -> ViewInputs:
    """Inputs of ``render``: the render and the refined field.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light``, ``render`` and ``lb_resolution``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`); what is computed is kept there.

    Returns
    -------
    ViewInputs
        ``result`` and ``field`` set.
    """
    cache = {} if cache is None else cache
    return ViewInputs(scene, _light_index(scene, options), result=_result(scene, options, cache),
                      field=_field(scene, options, cache))


def lightbuffer_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None) -> ViewInputs:
    """Inputs of ``lightbuffer``: the light-buffer engine's setup of the light and its walk for the point.

    Always ``engine="lightbuffer"`` (:data:`VIEW_ENGINES`), whatever the library's default engine is: the view
    draws the paper's lb-regions.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light``, ``point`` and ``lb_resolution``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`: ``point``); what is computed is kept there.

    Returns
    -------
    ViewInputs
        ``point``, ``setup`` and ``explanation`` set.

    Raises
    ------
    ViewError
        For a distant light (:data:`DISTANT_LIGHT_BUFFER`).
    """
    from .api import ShadowSetup

    cache = {} if cache is None else cache
    k = _light_index(scene, options)
    why = unavailable("lightbuffer", scene, k)
    if why is not None:
        raise ViewError(why)
    point = _point(scene, options, cache)
    setup = ShadowSetup(scene, k, options.lb_resolution, engine=VIEW_ENGINES["lightbuffer"])
    return ViewInputs(scene, k, point=point, setup=setup, explanation=setup.explain(point))


def luxels_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None,
                  engine: str = VIEW_ENGINES["luxels"]) -> ViewInputs:
    """Inputs of ``luxels``: the light in each of :data:`lightbuffer_viz.viz.luxels_view.PATTERNS` and the point's walk for each.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light``, ``point`` and ``lb_resolution``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`: ``point``); what is computed is kept there.
    engine : {"clusters", "lightbuffer"}, default ``VIEW_ENGINES["luxels"]`` ("clusters")
        The exact engine whose walk is explained.

    Returns
    -------
    ViewInputs
        ``point``, ``lights`` and ``explanations`` set.
    """
    from .api import ShadowSetup
    from .scene.variants import scene_with_lights, with_pattern
    from .viz.luxels_view import PATTERNS

    cache = {} if cache is None else cache
    k = _light_index(scene, options)
    point = _point(scene, options, cache)
    twins, infos = [], []
    for pattern in PATTERNS:
        twin = with_pattern(scene.lights[k], pattern)
        lights = list(scene.lights)
        lights[k] = twin
        setup = ShadowSetup(scene_with_lights(scene, lights), k, options.lb_resolution, engine=engine)
        twins.append(twin)
        infos.append(setup.explain(point))
    return ViewInputs(scene, k, point=point, lights=twins, explanations=infos)


def scene_inputs(scene: Scene, options: ViewOptions, cache: dict | None = None) -> ViewInputs:
    """Inputs of ``wireframe`` and ``anaglyph``: the scene alone.

    Parameters
    ----------
    scene : Scene
        The scene.
    options : ViewOptions
        ``light``.
    cache : dict, optional
        Unused.

    Returns
    -------
    ViewInputs
    """
    return ViewInputs(scene, _light_index(scene, options))


# ------------------------------------------------------------------ drawing, per view
def _kw(off_screen, window_size, plotter):
    kw = {"off_screen": off_screen, "plotter": plotter}
    if window_size is not None:
        kw["window_size"] = tuple(window_size)
    return kw


def _draw_classification(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.classification import classification_plotter

    return classification_plotter(inputs.scene, inputs.field, light=inputs.light,
                                  **_kw(off_screen, window_size, plotter))


def _draw_heatmap(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.heatmap import heatmap_plotter

    return heatmap_plotter(inputs.scene, inputs.field, **_kw(off_screen, window_size, plotter))


def _draw_lightbuffer(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.lightbuffer_view import lightbuffer_plotter

    return lightbuffer_plotter(inputs.scene, inputs.setup, inputs.explanation, inputs.point,
                               **_kw(off_screen, window_size, plotter))


def _draw_luxels(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.luxels_view import luxels_plotter

    return luxels_plotter(inputs.lights, inputs.explanations, inputs.point, **_kw(off_screen, window_size, plotter))


def _draw_sampling(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.sampling import sampling_plotter

    return sampling_plotter(inputs.result, light=inputs.light, **_kw(off_screen, window_size, plotter))


def _draw_render(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.render_view import render_plotter

    return render_plotter(inputs.scene, inputs.result, inputs.field, **_kw(off_screen, window_size, plotter))


def _draw_wireframe(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.wireframe import subdivision_wireframe

    return subdivision_wireframe(inputs.scene, **_kw(off_screen, window_size, plotter))


def _draw_anaglyph(inputs, plotter=None, off_screen=True, window_size=None):
    """The anaglyph (:func:`~lightbuffer_viz.viz.wireframe.anaglyph_wireframe`); with ``plotter`` (an embedded
    one, such as the GUI's), its actors, camera and the render window's stereo settings moved into it."""
    from .viz.wireframe import anaglyph_wireframe

    kw = {} if window_size is None else {"window_size": tuple(window_size)}
    if plotter is None:
        return anaglyph_wireframe(inputs.scene, off_screen=off_screen, **kw)
    src = anaglyph_wireframe(inputs.scene, off_screen=True, **kw)
    try:
        p = plotter
        p.clear()
        p.enable_lightkit()
        p.set_background(src.renderer.background_color)
        for name, actor in list(src.renderer.actors.items()):
            p.add_actor(actor, name=name, reset_camera=False)
        p.camera_position = src.camera_position
        p.camera.view_angle = src.camera.view_angle
        p.camera.SetEyeAngle(src.camera.GetEyeAngle())
        p.enable_stereo_render()
        rw, sw = p.ren_win, src.ren_win
        rw.SetStereoType(sw.GetStereoType())
        rw.SetAnaglyphColorMask(*sw.GetAnaglyphColorMask())
        rw.SetAnaglyphColorSaturation(sw.GetAnaglyphColorSaturation())
    finally:
        src.close()
    return p


def _draw_terminator(inputs, plotter=None, off_screen=True, window_size=None):
    from .viz.heatmap import terminator_plotter

    return terminator_plotter(inputs.scene, inputs.faceted, inputs.field, light=inputs.light,
                              **_kw(off_screen, window_size, plotter))


def _layout(name):
    """The subplot layout of a view (its module's ``LAYOUT``), looked up when drawn (viz imports PyVista)."""
    def layout(scene):
        from .viz import classification, heatmap, lightbuffer_view, luxels_view, render_view

        if name == "heatmap":
            return heatmap.layout(scene)
        modules = {"classification": classification, "lightbuffer": lightbuffer_view, "luxels": luxels_view,
                   "render": render_view}
        if name in modules:
            return dict(modules[name].LAYOUT)
        return {"shape": (1, 2)} if name == "terminator" else {"shape": (1, 1)}
    layout.__name__ = f"layout_{name}"
    return layout


def _spec(name, title, description, needs_field, inputs, draw):
    return ViewSpec(name, title, description, needs_field, inputs, draw, _layout(name))


#: every view, in the order of ``lbviz view --view`` and of the GUI's tabs: name -> :class:`ViewSpec`
VIEWS: dict[str, ViewSpec] = {s.name: s for s in (
    _spec("classification", "Classification", "receivers lit / penumbra / umbra for the light; right: an overview "
          "with the light, whose two balls (the light, its aim) you drag to move it", True, field_inputs,
          _draw_classification),
    _spec("heatmap", "Heatmap", "continuous occlusion per light (0 lit, 1 umbra)", True, field_inputs,
          _draw_heatmap),
    _spec("lightbuffer", "Lightbuffer", "the light buffer's B x B lb-regions, the probed point's neighbourhood and "
          "the regions and candidate triangles its walk examined", True, lightbuffer_inputs, _draw_lightbuffer),
    _spec("luxels", "Luxels", "the light seen from the probed point: luxels visible / hidden, the occluders "
          "projected onto the light (the filled clusters' outlines, leaf triangles)", True, luxels_inputs,
          _draw_luxels),
    _spec("sampling", "Sampling", "which pixels the adaptive interpolation computed exactly, by pass", False,
          render_inputs, _draw_sampling),
    _spec("render", "Render", "the shaded image beside the 3-D scene with the same shading per vertex", True,
          render_field_inputs, _draw_render),
    _spec("wireframe", "Wireframe", "the triangles the scene's meshes were subdivided into (B-spline patches in "
          "colour, other meshes grey)", False, scene_inputs, _draw_wireframe),
    _spec("anaglyph", "Anaglyph", "red/cyan stereo of the wireframe (red-cyan glasses, red on the left eye)", False,
          scene_inputs, _draw_anaglyph),
    _spec("terminator", "Terminator", "a light's occlusion on the flat triangles beside the smooth surface, on "
          "the curved receivers", True, terminator_inputs, _draw_terminator),
)}


def view_names() -> list[str]:
    """The views' names, in order (``lbviz view --view`` choices, the GUI's tab keys).

    Returns
    -------
    list of str
    """
    return list(VIEWS)


def view(name: str) -> ViewSpec:
    """The registry's entry ``name``.

    Parameters
    ----------
    name : str
        A view's name (:func:`view_names`).

    Returns
    -------
    ViewSpec

    Raises
    ------
    ViewError
        For an unknown name (the known ones listed).
    """
    try:
        return VIEWS[name]
    except KeyError:
        raise ViewError(f"unknown view {name!r}: the views are {', '.join(VIEWS)}") from None


def draw_view(name: str, scene: Scene, options: ViewOptions | None = None, cache: dict | None = None,
              plotter: pyvista.Plotter | None = None, off_screen: bool = True,
              window_size: Sequence[int] | None = None) -> pyvista.Plotter:
    """Compute view ``name``'s inputs and draw it: ``spec.draw(spec.inputs(scene, options, cache), ...)``.

    Parameters
    ----------
    name : str
        The view (:func:`view_names`).
    scene : Scene
        The scene.
    options : ViewOptions, optional
        Default ``ViewOptions()``.
    cache : dict, optional
        Pieces already computed (:data:`PIECES`); what is computed is kept there.
    plotter : pyvista.Plotter, optional
        Draw into this plotter (of the view's ``layout``; cleared first).
    off_screen : bool, default True
        Render headless; False opens a window on ``show()``.
    window_size : (int, int), optional
        Window size in pixels (default the view function's).

    Returns
    -------
    pyvista.Plotter

    Raises
    ------
    ViewError
        For an unknown view, or a view the scene cannot give (``terminator`` without a curved receiver,
        a field view where no mesh receives shadows).
    """
    spec = view(name)
    inputs = spec.inputs(scene, options or ViewOptions(), {} if cache is None else cache)
    return spec.draw(inputs, plotter=plotter, off_screen=off_screen, window_size=window_size)

