"""Scene files: TOML -> :class:`~lightbuffer_viz.scene.Scene`.

Every problem in a file raises :class:`~lightbuffer_viz.errors.SceneError`
with the file (as given), the dotted field (``"lights[1].radius"``) and what
is allowed; every table refuses keys it does not know.  Paths inside a file
(``meshes[k].file``, ``lights[k].mask``) are relative to the file's folder.

Format (all tables but ``[[meshes]]`` optional)::

    [scene]
    name = "paper-like"          # default: the file's stem
    description = "one line"
    ambient = [0.03, 0.03, 0.03]     # linear RGB ambient light, each in [0, 1]
    background = [1.0, 1.0, 1.0]     # linear RGB of pixels that see no surface, each in [0, 1]

    [materials.matte]            # any number of named materials
    diffuse = [0.8, 0.8, 0.8]    # each in [0, 1]
    specular = [0.1, 0.1, 0.1]   # each in [0, 1]
    shininess = 20.0             # > 0

    [[meshes]]                   # at least one
    name = "ground"              # default "mesh<k>"
    primitive = "plane"          # exactly one of primitive | file | pyvista_example | patch | control_points
    size = [8.0, 8.0]            # a primitive's parameters (see PRIMITIVES)
    # file = "../meshes/thing.ply"      read with pyvista.read, then its triangulated surface
    # pyvista_example = "airplane"      one of EXAMPLES (offline data only)
    # patch = "patches/dome.toml"       a bicubic uniform B-spline patch file: a TOML file with
    #                                   control_points (as below), optional tolerance and description
    # control_points = [[[x, y, z], ...], ...]   an inline control net: m rows (along u) of
    #                                   n points (along v), 4 <= m, n <= 256
    tolerance = 0.012            # patch / control_points: flatness tolerance relative to the
    #                              patch's size (its Bezier control points' box diagonal), 1e-5..1
    #                              (default: the patch file's, else patches.DEFAULT_TOLERANCE = 0.012);
    #                              see scene/patches.py
    scale = 1.0                  # number or 3 numbers, non-zero
    rotate_deg = [0, 0, 90]      # file / pyvista_example / patch (primitives that take it: a parameter)
    translate = [0, 0, 0]
    material = "matte"           # default "default"
    casts_shadows = true
    receives_shadows = true

    [[lights]]                   # zero or more
    name = "key"                 # default "light<k>"
    shape = "disk"               # disk | rectangle | polygon | mask | point | distant
    center = [0, -8, 15]
    aim = [0, 0, 0.5]            # default: centre of the meshes' bounding box
    up = [0, 0, 1]               # up, pattern, seed, intensity: not for point
    radius = 0.5                 # disk
    width = 2.0                  # rectangle; mask (whole array; or give radius)
    height = 0.5                 # rectangle; optional for mask
    #   mask lights take radius (equal-area radius of the lit cells) or width
    vertices = [[0, 0], [1, 0], [0, 1]]   # polygon, light-plane (u, v) offsets
    mask = "../lights/paper_disk_16x16_100.txt"   # mask (see load_mask)
    direction = [0.3, -0.5, 0.8] # distant: toward the light (no center, aim or attenuation)
    angular_diameter = 0.53      # distant: degrees, 0 < a < 30 (the sun: about 0.53)
    luxels = 16                  # 1..64, or [gx, gy] for rectangle / polygon (not for mask, point)
    pattern = "grid"             # grid | jittered
    seed = 0
    intensity = [[1.0, ...], ...]        # (gy, gx) relative luxel intensities
    transmission = [[1.0, ...], ...]     # (gy, gx) window transmission in [0, 1] per luxel
    color_temperature = 6500.0   # 1000..25000 K, a black body -> light.color["temperature"]
    illuminant = "D65"           # -> light.color["illuminant"]; not with color_temperature;
    #   a CIE 1931 2-degree illuminant of colour-science (A, D50, D65, FL2 ...; F1..F12 = FL1..FL12)
    power = 1.0                  # > 0 -> light.color["power"]
    attenuation = "none"         # none | inverse_square | spot (shading only)
    spot_angle = 30.0            # spot only: outer half-angle, degrees, 0 < a < 90
    spot_softness = 5.0          # spot only: fade width, degrees, 0 <= s <= spot_angle
    #                              (default 5, or spot_angle if that is smaller)

    [camera]
    eye = [0, -10, 5]
    look_at = [0, 0, 0]
    up = [0, 0, 1]
    fov = 30.0                   # vertical, degrees, 1..170
    width = 768                  # pixels, 1..8192
    height = 768

    [site]                       # where on Earth, for sun studies (lbviz sun; see scene/site.py)
    latitude = 45.76             # degrees, north positive (required in [site])
    longitude = 4.84             # degrees, east positive (required in [site])
    timezone = "Europe/Paris"    # IANA time zone of the times given (default "UTC")
    altitude = 170.0             # metres above sea level (default 0)
    north = [0.0, 1.0, 0.0]      # the scene's direction of geographic north (default +y; z is up)

A mesh is built (primitive, file, example or patch), then scaled, rotated
(about x, then y, then z) and translated about the world origin
(:meth:`Mesh.transformed`; a patch's control net is transformed with it).
A patch is subdivided to its tolerance (:func:`.patches.tessellate`) into
one mesh whose faces keep their patch id and vertices their ``(u, v)``.
"""

import contextlib
import os
import tomllib
import warnings
from pathlib import Path

import numpy as np

from .. import memory
from ..errors import SceneError
from .light import ATTENUATIONS, SHAPES, AreaLight, load_mask
from .mesh import Mesh
from .patches import DEFAULT_TOLERANCE, check_tolerance, control_net, patch_mesh, read_patch_file
from .primitives import PRIMITIVES
from .scene import Camera, Material, Scene
from .site import Site
from .validate import boolean, choice, describe, integer, number, positive, real_array, text, vec3

#: ``pyvista_example`` names -> ``pyvista.examples`` loader.  Only loaders of
#: data shipped inside PyVista (never ``download_*``), so scenes load offline.
EXAMPLES = {"airplane": "load_airplane", "ant": "load_ant", "nut": "load_nut", "sphere": "load_sphere"}


#: Largest primitive ``resolution`` per axis: a typo should not ask for
#: billions of triangles.
MAX_RESOLUTION = 4096

_TOP_KEYS = ("scene", "materials", "meshes", "lights", "camera", "site")
_MESH_SOURCES = ("primitive", "file", "pyvista_example", "patch", "control_points")
_MESH_COMMON = ("name", "material", "casts_shadows", "receives_shadows", "scale", "translate", "flip_normals")
_LIGHT_COMMON = ("name", "shape", "center", "aim", "color_temperature", "illuminant", "power",
                 "attenuation", "spot_angle", "spot_softness")
_LIGHT_AREA = ("up", "pattern", "seed", "intensity", "transmission")
#: shape -> (its keys besides the common ones, the keys it requires)
_LIGHT_SHAPE_KEYS = {
    "disk": (("radius", "luxels"), ("radius",)),
    "rectangle": (("width", "height", "luxels"), ("width", "height")),
    "polygon": (("vertices", "luxels"), ("vertices",)),
    "mask": (("mask", "radius", "width", "height"), ("mask",)),
    "point": ((), ()),
    "distant": (("direction", "angular_diameter", "luxels"), ("direction", "angular_diameter")),
}
#: every key some mesh / light may have: a misspelt key is reported before anything else
_ANY_MESH_KEY = set(_MESH_COMMON + _MESH_SOURCES + ("rotate_deg", "tolerance")).union(*(p for _, p in PRIMITIVES.values()))
_ANY_LIGHT_KEY = set(_LIGHT_COMMON + _LIGHT_AREA).union(*(own for own, _ in _LIGHT_SHAPE_KEYS.values()))
#: primitive -> (number of ``size`` values, smallest ``resolution`` per axis; one entry = a single int)
_PRIMITIVE_LIMITS = {
    "plane": (2, (1, 1)), "sphere": (None, (3, 2)), "box": (3, (1,)), "torus": (None, (3, 3)),
    "bump": (2, (1, 1)), "saddle": (2, (1, 1)), "arch": (2, (1, 1)),
}


def load_scene(path: str | Path) -> Scene:
    """Read a TOML scene file into a validated :class:`Scene`.

    Parameters
    ----------
    path : str or os.PathLike
        The scene file, or the name of a shipped scene (``"paper_like"``; see
        :mod:`lightbuffer_viz.examples`).  Relative paths inside it are taken from its folder.

    Returns
    -------
    Scene
        With ``source`` set to ``str(path)``.

    Raises
    ------
    SceneError
        For any problem: the file is missing or not TOML, a key is unknown, a
        value has the wrong type or range, a referenced file cannot be read,
        or the scene fails :class:`Scene`'s own checks (a light facing away,
        shadow casters behind a light's plane).

    Examples
    --------
    >>> scene = load_scene("sphere_on_plane")  # doctest: +SKIP
    >>> scene.n_triangles  # doctest: +SKIP
    2210
    """
    from ..examples import resolve_scene

    path = resolve_scene(path)
    source = str(path)
    return scene_from_tables(read_tables(path), source, Path(path).parent, Path(path).stem)


def read_tables(path: str | os.PathLike) -> dict:
    """The parsed TOML of a scene file, with the loader's errors for a missing or unreadable file.

    Parameters
    ----------
    path : str or os.PathLike
        The scene file.

    Returns
    -------
    dict
        Its tables, as :mod:`tomllib` returns them.

    Raises
    ------
    SceneError
        The file is missing, not UTF-8 or not TOML.
    """
    return _read_toml(Path(path), str(path))


def scene_from_tables(tables: dict, source: str, base: str | os.PathLike, default_name: str = "scene") -> Scene:
    """The :class:`Scene` of a scene file's parsed tables (what :func:`load_scene` builds once it has read
    the file); the scene writer (:mod:`.writer`) and scenes made around a bare mesh go through here too.

    Parameters
    ----------
    tables : dict
        The TOML's tables, as :mod:`tomllib` returns them.
    source : str
        Named in every error (the file, or what the tables were made from).
    base : str or os.PathLike
        The folder relative paths inside (``file``, ``patch``, ``mask``) are taken from.
    default_name : str
        The scene's name when ``[scene].name`` is absent (the file's stem).
    """
    source, base = str(source), Path(base)
    data = _Table(tables, source, "")
    data.allow(_TOP_KEYS)

    info = data.table("scene")
    info.allow(("name", "description", "ambient", "background"))
    name = info.get("name", text, default_name)
    description = info.get("description", _string, "")
    looks = {key: info.get(key, _unit_rgb) for key in ("ambient", "background") if key in info}

    materials = {"default": Material()}
    for key, value in data.table("materials").data.items():
        materials[key] = _material(_Table(value, source, f"materials.{key}"), key)

    entries = data.array("meshes")
    if not entries:
        raise SceneError(source, "meshes", "the scene has no meshes; add at least one [[meshes]] table")
    meshes = [_mesh(t, k, base, materials) for k, t in enumerate(entries)]
    _unique([m.name for m in meshes], source, "meshes")

    bounds = np.vstack([m.bounds() for m in meshes])
    centre = 0.5 * (bounds.min(axis=0) + bounds.max(axis=0))
    lights = [_light(t, k, base, centre) for k, t in enumerate(data.array("lights"))]
    _unique([light.name for light in lights], source, "lights")

    camera = _camera(data.table("camera")) if "camera" in data else None
    site = Site.from_table(tables["site"], source) if "site" in tables else None
    return Scene(meshes, lights, materials, camera, name=name, description=description, source=source, site=site,
                 **looks)


def mesh_from_table(table: dict, source: str, base: str | os.PathLike, materials: dict | None = None,
                    index: int = 0) -> Mesh:
    """One :class:`Mesh` from a ``[[meshes]]`` table, checked as the loader checks it.

    Parameters
    ----------
    table : dict
        The mesh's table (``primitive``, ``file``, ``patch`` ... as in a scene file).
    source : str
        Named in every error.
    base : str or os.PathLike
        The folder its relative paths are taken from.
    materials : dict or None
        Name -> :class:`Material`: those the table may name (default only ``"default"``).
    index : int
        Its place in ``meshes``: errors say ``meshes[index]``, the default name is ``mesh<index>``.

    Returns
    -------
    Mesh

    Raises
    ------
    SceneError
        Naming ``source`` and the field, as the loader does.
    """
    materials = {"default": Material(), **(materials or {})}
    return _mesh(_Table(table, str(source), f"meshes[{index}]"), index, Path(base), materials)


def light_from_table(table: dict, source: str, base: str | os.PathLike, aim: "np.typing.ArrayLike",
                     index: int = 0) -> AreaLight:
    """One :class:`AreaLight` from a ``[[lights]]`` table, checked as the loader checks it.

    Parameters
    ----------
    table : dict
        The light's table (``shape``, ``center``, ``aim``, ``radius`` ... as in a scene file).
    source : str
        Named in every error.
    base : str or os.PathLike
        The folder a ``mask`` file is taken from.
    aim : (3,) array_like of float
        The point it aims at when the table gives none (the loader's: its meshes' centre).
    index : int
        Its place in ``lights`` (errors say ``lights[index]``).

    Returns
    -------
    AreaLight

    Raises
    ------
    SceneError
        Naming ``source`` and the field, as the loader does.
    """
    return _light(_Table(table, str(source), f"lights[{index}]"), index, Path(base), np.asarray(aim, float))


# ---------------------------------------------------------------------- tables
class _Table:
    """One TOML table and its dotted field path: typed look-ups and an unknown-key check.

    Parameters
    ----------
    value : object
        What the file holds there (refused unless it is a table).
    source : str
        The scene file, for errors.
    field : str
        Dotted path of the table (``""`` for the top level).
    """

    def __init__(self, value, source, field):
        if not isinstance(value, dict):
            raise SceneError(source, field, f"expected a table, got {describe(value)}")
        self.data, self.source, self.field = value, source, field

    def at(self, key):
        """Dotted path of ``key`` in this table."""
        return f"{self.field}.{key}" if self.field else key

    def __contains__(self, key):
        return key in self.data

    def allow(self, allowed):
        """Refuse any key not in ``allowed``."""
        for key in self.data:
            if key not in allowed:
                raise SceneError(self.source, self.at(key), f"unknown key; allowed keys: {', '.join(sorted(allowed))}")

    def require(self, *keys):
        """Refuse a table that lacks any of ``keys``."""
        for key in keys:
            if key not in self.data:
                raise SceneError(self.source, self.at(key), "missing; this key is required here")

    def get(self, key, check, default=None, *args):
        """``check(value, source, field, *args)`` of ``key``'s value, or ``default`` when absent."""
        if key not in self.data:
            return default
        return check(self.data[key], self.source, self.at(key), *args)

    def table(self, key):
        """The sub-table ``key`` (empty when absent)."""
        return _Table(self.data.get(key, {}), self.source, self.at(key))

    def array(self, key):
        """The array of tables ``key`` (``[[key]]``; empty when absent), as :class:`_Table` s."""
        value = self.data.get(key, [])
        if not isinstance(value, list):
            raise SceneError(self.source, self.at(key), f"expected an array of tables ([[{key}]]), got {describe(value)}")
        return [_Table(v, self.source, f"{self.at(key)}[{k}]") for k, v in enumerate(value)]


def _read_toml(path, source):
    try:
        raw = path.read_bytes()
    except FileNotFoundError:
        raise SceneError(source, "", "file not found") from None
    except OSError as e:
        raise SceneError(source, "", f"cannot read the file: {e.strerror}") from None
    try:
        return tomllib.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise SceneError(source, "", "not UTF-8 text; a TOML scene file must be UTF-8") from None
    except tomllib.TOMLDecodeError as e:
        raise SceneError(source, "", f"invalid TOML: {e}") from None


# ------------------------------------------------------------------- sections
def _material(t, key):
    t.allow(("diffuse", "specular", "shininess"))
    default = Material()
    return Material(name=key,
                    diffuse=t.get("diffuse", _unit_rgb, default.diffuse),
                    specular=t.get("specular", _unit_rgb, default.specular),
                    shininess=t.get("shininess", positive, default.shininess))


def _mesh(t, k, base, materials):
    src = t.source
    t.allow(_ANY_MESH_KEY)
    given = [key for key in _MESH_SOURCES if key in t]
    if len(given) != 1:
        raise SceneError(src, t.field, f"needs exactly one of {', '.join(_MESH_SOURCES[:3])}; "
                         f"got {', '.join(given) or 'none'} (or, for a B-spline patch, one of "
                         f"{', '.join(_MESH_SOURCES[3:])})")
    kind = given[0]
    options = {"name": t.get("name", text, f"mesh{k}"),
               "material": t.get("material", text, "default"),
               "casts_shadows": t.get("casts_shadows", boolean, True),
               "receives_shadows": t.get("receives_shadows", boolean, True),
               "source": src}
    if options["material"] not in materials:
        raise SceneError(src, t.at("material"), f"unknown material {options['material']!r}; "
                         f"defined: {', '.join(sorted(materials))}")
    rotate = (0.0, 0.0, 0.0)
    if kind == "primitive":
        prim = t.get("primitive", choice, None, tuple(PRIMITIVES))
        build, params = PRIMITIVES[prim]
        t.allow(_MESH_COMMON + ("primitive",) + tuple(params))
        kwargs = {p: _PRIMITIVE_PARAMETERS[p](t.data[p], src, t.at(p), prim) for p in params if p in t}
        if "resolution" in kwargs:  # refuse before building what could not be shadowed in memory
            res = kwargs["resolution"]
            cells = int(np.prod(res)) if np.ndim(res) else 6 * int(res) ** 2
            n_tri = 2 * cells
            memory.require(n_tri * (memory.BYTES_PER_TRIANGLE + 64),
                           f"{src}: {t.at('resolution')} = {list(np.atleast_1d(res))} "
                           f"({prim}: about {n_tri:,} triangles)",
                           f"lower {t.at('resolution')}")
        mesh = build(**kwargs, **options)
    elif kind in ("patch", "control_points"):
        t.allow(_MESH_COMMON + (kind, "rotate_deg", "tolerance"))
        if kind == "patch":
            net, tol = read_patch_file((base / t.get("patch", text)).resolve(), src, t.at("patch"))
        else:
            net, tol = control_net(t.data["control_points"], src, t.at("control_points")), None
        tol = t.get("tolerance", check_tolerance, DEFAULT_TOLERANCE if tol is None else tol)
        mesh = patch_mesh(net, tol, **options)
        rotate = t.get("rotate_deg", vec3, rotate)
    else:
        t.allow(_MESH_COMMON + (kind, "rotate_deg"))
        if kind == "file":
            path = (base / t.get("file", text)).resolve()
            vertices, faces = _read_surface(path, src, t.at("file"))
        else:
            vertices, faces = _example_surface(t.get("pyvista_example", choice, None, tuple(EXAMPLES)),
                                               src, t.at("pyvista_example"))
        mesh = Mesh(vertices, faces, **options)
        rotate = t.get("rotate_deg", vec3, rotate)
    mesh = mesh.transformed(scale=t.get("scale", _scale, 1.0), rotate_deg=rotate,
                            translate=t.get("translate", vec3, (0.0, 0.0, 0.0)))
    return mesh.flipped() if t.get("flip_normals", boolean, False) else mesh


def _light(t, k, base, centre):
    src = t.source
    t.allow(_ANY_LIGHT_KEY)
    t.require("shape")
    shape = t.get("shape", choice, None, SHAPES)
    own, required = _LIGHT_SHAPE_KEYS[shape]
    if "luxels" in t and shape in ("mask", "point"):
        why = "the mask file sets the luxel grid" if shape == "mask" else "a point light is one luxel"
        raise SceneError(src, t.at("luxels"), f"not allowed with shape = {shape!r} ({why})")
    if shape == "distant":  # at infinity: a direction, no centre or aim, no fall-off
        common = tuple(key for key in _LIGHT_COMMON if key not in ("center", "aim", "attenuation", "spot_angle",
                                                                   "spot_softness"))
        for key in ("center", "aim", "attenuation", "spot_angle", "spot_softness"):
            if key in t:
                why = ("it has a direction instead of a center and aim" if key in ("center", "aim") else
                       "parallel light has no distance to fall off over and no spot cone; set its "
                       "irradiance with power")
                raise SceneError(src, t.at(key), f"unknown key for shape = 'distant' (a light at infinity: {why}); "
                                 f"allowed keys: {', '.join(sorted(common + own + _LIGHT_AREA))}")
        t.allow(common + own + _LIGHT_AREA)
    else:
        t.allow(_LIGHT_COMMON + own + (_LIGHT_AREA if shape != "point" else ()))
    t.require(*(() if shape == "distant" else ("center",)), *required)
    where = {"name": t.get("name", text, f"light{k}"), "source": src, "field": t.field}
    center, aim = t.data.get("center"), t.data.get("aim", centre)
    if shape == "distant":
        kwargs = {key: t.data[key] for key in own + _LIGHT_AREA if key in t and key != "transmission"}
        light = AreaLight.distant(**kwargs, **where)
    elif shape == "point":
        light = AreaLight.point(center, aim, **where)
    else:
        kwargs = {key: t.data[key] for key in own + _LIGHT_AREA if key in t and key != "transmission"}
        if shape == "mask":
            kwargs["mask"] = load_mask(base / t.get("mask", text), src, t.at("mask"))
            light = AreaLight.from_mask(center, aim, **kwargs, **where)
        else:
            light = getattr(AreaLight, shape)(center, aim, **kwargs, **where)
    if "color_temperature" in t and "illuminant" in t:
        raise SceneError(src, t.at("illuminant"), "give either color_temperature or illuminant, not both")
    for key, name, check, args in (("color_temperature", "temperature", number, (1000, 25000)),
                                   ("illuminant", "illuminant", _illuminant, ()),
                                   ("power", "power", positive, ())):
        if key in t:
            light.color[name] = t.get(key, check, None, *args)
    _attenuation(t, light)
    if "transmission" in t:
        light = light.with_transmission(t.data["transmission"], src, t.at("transmission"))
    return light


def _attenuation(t, light):
    """Set ``light.attenuation`` / ``spot_angle`` / ``spot_softness`` from the light table ``t``."""
    light.attenuation = t.get("attenuation", choice, "none", ATTENUATIONS)
    if light.attenuation != "spot":
        for key in ("spot_angle", "spot_softness"):
            if key in t:
                raise SceneError(t.source, t.at(key), f"only allowed with attenuation = 'spot' "
                                 f"(got attenuation = {light.attenuation!r})")
        return
    angle = t.get("spot_angle", number, light.spot_angle)
    if not 0 < angle < 90:
        raise SceneError(t.source, t.at("spot_angle"), f"must be > 0 and < 90 (degrees), got {angle!r}")
    softness = t.get("spot_softness", number, min(light.spot_softness, angle))
    if not 0 <= softness <= angle:
        raise SceneError(t.source, t.at("spot_softness"),
                         f"must be from 0 to spot_angle = {angle!r} (degrees), got {softness!r}")
    light.spot_angle, light.spot_softness = angle, softness


def _camera(t):
    """The camera of table ``t``: :class:`Camera` checks it; its errors are re-raised naming this file."""
    t.allow(("eye", "look_at", "up", "fov", "width", "height"))
    try:
        return Camera(**t.data)
    except SceneError as e:  # Camera names the field "camera.<key>"; the file's path of that key
        raise SceneError(t.source, t.at(e.field.rpartition(".")[2]), e.problem) from None


# --------------------------------------------------------------- mesh sources
def _read_surface(path, source, field):
    """Vertices and triangles of the surface of a file PyVista can read."""
    if not path.is_file():
        raise SceneError(source, field, f"mesh file not found: {path}")
    import pyvista  # only scenes that read files pay for importing PyVista

    return _surface_arrays(lambda: pyvista.read(path), source, field, f"mesh file {path}")


def _example_surface(name, source, field):
    """Vertices and triangles of one of PyVista's offline :data:`EXAMPLES`."""
    from pyvista import examples

    return _surface_arrays(getattr(examples, EXAMPLES[name]), source, field, f"pyvista example {name!r}")


@contextlib.contextmanager
def _quiet_vtk():
    """Keep VTK's own error output (its logger on stderr, PyVista's log records) off the terminal while a
    file is read; yields the list of VTK's error messages, for the one clear message we print instead."""
    import logging

    import vtk
    from pyvista.core.utilities.observers import VtkErrorCatcher

    cutoff = vtk.vtkLogger.GetCurrentVerbosityCutoff()
    vtk.vtkLogger.SetStderrVerbosity(vtk.vtkLogger.VERBOSITY_OFF)
    logging.disable(logging.CRITICAL)
    messages = []
    try:
        with VtkErrorCatcher(raise_errors=False, send_to_logging=False) as catcher:
            yield messages
            messages.extend(str(e).split("): ", 1)[-1].strip().splitlines()[0] for e in catcher.events)
    finally:
        logging.disable(logging.NOTSET)
        vtk.vtkLogger.SetStderrVerbosity(cutoff)


def _surface_arrays(load, source, field, what):
    """Run ``load()``, take ``.extract_surface().triangulate()``; (V, 3) points, (F, 3) faces.

    Warnings of the reader (VTK reports unreadable files that way) are caught
    and quoted in the error when no triangles come out.
    """
    with warnings.catch_warnings(record=True) as caught, _quiet_vtk() as vtk_errors:
        warnings.simplefilter("always")
        try:
            data = load()
            try:  # PyVista >= 0.49 asks for the algorithm (None: chosen per dataset, its recommendation)
                surface = data.extract_surface(algorithm=None).triangulate()
            except TypeError:
                surface = data.extract_surface().triangulate()
        except Exception as e:  # PyVista / VTK raise many kinds for unreadable data
            first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            raise SceneError(source, field, f"cannot read {what}: {first}") from None
    if surface.n_cells == 0:
        # the reader's own complaint if it made one (not an unrelated deprecation notice)
        notes = vtk_errors + [str(w.message).strip().splitlines()[-1].strip(' "') for w in caught
                              if not issubclass(w.category, (DeprecationWarning, FutureWarning))]
        note = notes[0] if notes else "it holds no polygons"
        raise SceneError(source, field, f"cannot read {what}: no triangles ({note})")
    faces = np.asarray(surface.faces).reshape(-1, 4)[:, 1:]
    return np.asarray(surface.points, dtype=np.float64), faces


# ------------------------------------------------------------- value checkers
def _string(value, source, field):
    if not isinstance(value, str):
        raise SceneError(source, field, f"expected a string, got {describe(value)}")
    return value


def _illuminant(value, source, field):
    name = text(value, source, field)
    from ..colour import illuminant_xy  # colour-science is imported only by scenes that name one

    illuminant_xy(name, source, field)
    return name


def _unit_rgb(value, source, field):
    rgb = vec3(value, source, field)
    if np.any((rgb < 0) | (rgb > 1)):
        raise SceneError(source, field, f"each of the 3 values must be from 0 to 1, got {rgb.tolist()}")
    return tuple(rgb.tolist())


def _scale(value, source, field):
    s = vec3(value, source, field) if isinstance(value, list) else number(value, source, field)
    if np.any(np.asarray(s) == 0):
        raise SceneError(source, field, "must be a non-zero number or 3 non-zero numbers")
    return s


def _vector(value, source, field, prim):
    return vec3(value, source, field)


def _normal(value, source, field, prim):
    n = vec3(value, source, field)
    if not np.linalg.norm(n) > 0:
        raise SceneError(source, field, "must be a non-zero vector")
    return n


def _size(value, source, field, prim):
    n = _PRIMITIVE_LIMITS[prim][0]
    s = real_array(value, source, field, (n,))
    if np.any(s <= 0):
        raise SceneError(source, field, f"each of the {n} values must be > 0, got {s.tolist()}")
    return s


def _length(value, source, field, prim):
    return positive(value, source, field)


def _resolution(value, source, field, prim):
    lows = _PRIMITIVE_LIMITS[prim][1]
    if len(lows) == 1:
        return integer(value, source, field, lows[0], MAX_RESOLUTION)
    if not isinstance(value, list) or len(value) != len(lows):
        ranges = ", ".join(f"{lo}..{MAX_RESOLUTION}" for lo in lows)
        raise SceneError(source, field, f"expected {len(lows)} integers ({ranges}), got {describe(value)}")
    return tuple(integer(v, source, f"{field}[{i}]", lo, MAX_RESOLUTION) for i, (v, lo) in enumerate(zip(value, lows)))


#: primitive parameter -> checker ``(value, source, field, primitive)``
_PRIMITIVE_PARAMETERS = {"center": _vector, "normal": _normal, "size": _size, "radius": _length,
                         "tube": _length, "height": _length, "resolution": _resolution, "rotate_deg": _vector}


def _unique(names, source, field):
    seen = set()
    for k, name in enumerate(names):
        if name in seen:
            raise SceneError(source, f"{field}[{k}].name", f"{name!r} is used twice; names must be unique")
        seen.add(name)
