"""Scenes back to TOML, and scenes made around a bare mesh file.

- :func:`read_document` — a scene file's tables (a :class:`SceneDocument`), every path in it absolute;
- :func:`mesh_document` / :func:`scene_for_mesh` — a working scene around a mesh file (``.stl``, ``.ply``,
  ``.obj``, ``.vtp``, ``.vtk``): a ground plane just below it, a disk light above it aimed at it, a
  camera framing it;
- :func:`save_scene` — a scene written as a TOML file that :func:`~.loader.load_scene` (and so
  ``lbviz field`` / ``render``) loads back to the same scene, bit for bit.

Meshes are written as the ``[[meshes]]`` tables they were made from (primitives, patches, files and
examples as in the source; mesh, patch and mask files by a path relative to the saved file), so they
rebuild identically; lights are written from the :class:`~.light.AreaLight` objects themselves (so a
light edited with :mod:`.variants` is saved as edited), and each light table is loaded back before
anything is written and compared with the light field by field: a light that would not come back
identically is an error, never a silently different file.
"""

import dataclasses
import math
import os
import re
from pathlib import Path

import numpy as np

from ..errors import SceneError
from .light import light_frame, load_mask
from .loader import light_from_table, mesh_from_table, read_tables, scene_from_tables
from .variants import given_size

#: the mesh file types :func:`mesh_document` takes (what ``pyvista.read`` reads as surfaces)
MESH_SUFFIXES = (".stl", ".ply", ".obj", ".vtp", ".vtk")
#: the keys of a ``[[meshes]]`` / ``[[lights]]`` table that hold a path (relative to the scene file)
_MESH_PATHS = ("file", "patch")
_LIGHT_PATHS = ("mask",)


@dataclasses.dataclass
class SceneDocument:
    """A scene as the tables of a scene file: what :func:`save_scene` writes besides the lights.

    Attributes
    ----------
    tables : dict
        ``scene``, ``materials``, ``meshes``, ``lights``, ``camera`` as :mod:`tomllib` reads them, with every
        path (``meshes[k].file``, ``meshes[k].patch``, ``lights[k].mask``) made absolute.
    source : str
        What it was made from (a scene file, a mesh file): named in errors.
    default_name : str
        The scene's name when ``[scene].name`` is absent.
    """

    tables: dict
    source: str
    default_name: str = "scene"

    def scene(self):
        """The :class:`~.scene.Scene` of these tables (built by the loader)."""
        return scene_from_tables(self.tables, self.source, Path(self.source).parent, self.default_name)

    def with_mesh(self, table):
        """A copy with one more ``[[meshes]]`` table (its paths absolute)."""
        tables = dict(self.tables)
        tables["meshes"] = list(tables.get("meshes", [])) + [_absolute(table, _MESH_PATHS, Path.cwd())]
        return dataclasses.replace(self, tables=tables)


def _absolute(table, keys, base):
    out = dict(table)
    for key in keys:
        if isinstance(out.get(key), str):
            out[key] = str((Path(base) / out[key]).resolve())
    return out


def read_document(path):
    """The :class:`SceneDocument` of a scene file (or a shipped scene's name); raises the loader's errors."""
    from ..examples import resolve_scene

    path = resolve_scene(path)
    tables = dict(read_tables(path))
    base = Path(path).parent
    for key, paths in (("meshes", _MESH_PATHS), ("lights", _LIGHT_PATHS)):
        if isinstance(tables.get(key), list):
            tables[key] = [_absolute(t, paths, base) if isinstance(t, dict) else t for t in tables[key]]
    return SceneDocument(tables, str(path), Path(path).stem)


# --------------------------------------------------------------- bare meshes
def mesh_table(path, name=None, translate=None, rotate_deg=None, scale=None, **options):
    """A ``[[meshes]]`` table reading the mesh file ``path`` (absolute), placed as given.

    ``options``: other keys of the table (``material``, ``casts_shadows``, ``receives_shadows``...).
    Transforms equal to the identity are left out.
    """
    table = {"name": name or Path(path).stem, "file": str(Path(path).resolve())}
    if scale is not None and np.any(np.asarray(scale, float) != 1.0):
        table["scale"] = _plain(scale)
    if rotate_deg is not None and np.any(np.asarray(rotate_deg, float) != 0.0):
        table["rotate_deg"] = _plain(rotate_deg)
    if translate is not None and np.any(np.asarray(translate, float) != 0.0):
        table["translate"] = _plain(translate)
    table.update({k: _plain(v) for k, v in options.items()})
    return table


def read_mesh(path, table=None, materials=None):
    """The :class:`~.mesh.Mesh` of a mesh file (or of ``table``, a :func:`mesh_table` for it), read and checked
    by the loader; a file that is missing, of another kind or unreadable raises one :class:`SceneError`
    naming it."""
    path = Path(path)
    if path.suffix.lower() not in MESH_SUFFIXES:
        raise SceneError(str(path), "", f"not a mesh file this reads (supported: {', '.join(MESH_SUFFIXES)}; "
                         "scene files are .toml)")
    table = mesh_table(path) if table is None else table
    try:
        return mesh_from_table(table, str(path), path.parent, materials)
    except SceneError as e:
        # the loader's message names the file as a scene's field ("meshes[0].file: cannot read mesh file
        # /abs/x.stl: ..."); here the file is the subject: name it once
        f, problem = Path(table["file"]), e.problem
        if problem == f"mesh file not found: {f}":
            problem = "file not found"
        elif problem.startswith(f"cannot read mesh file {f}: "):
            problem = "cannot read it as a mesh: " + problem[len(f"cannot read mesh file {f}: "):]
        raise SceneError(str(path), "", problem) from None


#: where :func:`mesh_document` puts the light: elevation and azimuth (degrees) seen from the mesh's centre,
#: distance and radius in mesh diagonals (a penumbra of about 1/7 of the mesh's height on the ground)
LIGHT_ELEVATION, LIGHT_AZIMUTH, LIGHT_DISTANCE, LIGHT_RADIUS = 55.0, -120.0, 3.0, 0.2
#: the camera: elevation, azimuth (degrees), vertical field of view (degrees), image size
CAMERA_ELEVATION, CAMERA_AZIMUTH, CAMERA_FOV, CAMERA_SIZE = 28.0, -55.0, 30.0, (640, 480)


def _direction(elevation, azimuth):
    e, a = math.radians(elevation), math.radians(azimuth)
    return np.array([math.cos(e) * math.cos(a), math.cos(e) * math.sin(a), math.sin(e)])


def placed_light(bounds, name="key", luxels=16):
    """A ``[[lights]]`` table: a disk light above the box ``bounds`` ((2, 3): low and high corners), aimed at
    its centre, at :data:`LIGHT_DISTANCE` diagonals, of radius :data:`LIGHT_RADIUS` diagonals (z is up)."""
    lo, hi = (np.asarray(b, float) for b in bounds)
    centre, diag = 0.5 * (lo + hi), float(np.linalg.norm(hi - lo))
    pos = centre + LIGHT_DISTANCE * diag * _direction(LIGHT_ELEVATION, LIGHT_AZIMUTH)
    return {"name": name, "shape": "disk", "center": _plain(pos), "aim": _plain(centre),
            "radius": float(LIGHT_RADIUS * diag), "luxels": int(luxels), "color_temperature": 5500.0, "power": 0.95}


def mesh_document(path, ground=True):
    """A :class:`SceneDocument` around the mesh file ``path``: the mesh (z up, as it is in the file), and

    - with ``ground``, a plane a little below its lowest point (by 1/1000 of its diagonal), larger than its
      footprint by what its shadow needs (half its footprint, its height, or a quarter of its diagonal on
      every side, the most of the three), receiving shadows;
    - a disk light above it, aimed at its centre (:func:`placed_light`), so the shadow has a visible penumbra;
    - a camera framing the mesh and its shadow.

    Raises :class:`SceneError` naming the file when it cannot be read as a mesh.
    """
    given, path = str(path), Path(path).resolve()
    materials = {"object": {"diffuse": [0.85, 0.62, 0.42], "specular": [0.15, 0.15, 0.15], "shininess": 24.0},
                 "ground": {"diffuse": [0.78, 0.78, 0.76]}}
    obj = mesh_table(path, material="object")
    mesh = read_mesh(given, obj, _materials(materials))
    lo, hi = mesh.bounds()
    ext = hi - lo
    diag = float(np.linalg.norm(ext))
    meshes = [obj]
    light = placed_light((lo, hi))
    # the shadow of the mesh's top on the ground, to frame it and make room for it
    d = _direction(LIGHT_ELEVATION, LIGHT_AZIMUTH)
    shift = -d[:2] / d[2] * ext[2]
    if ground:
        margin = max(0.5 * float(ext[:2].max()), float(ext[2]), 0.25 * diag)
        lo_g = np.minimum(lo[:2], lo[:2] + shift) - margin
        hi_g = np.maximum(hi[:2], hi[:2] + shift) + margin
        z = float(lo[2] - 1e-3 * diag)
        meshes.insert(0, {"name": "ground" if obj["name"] != "ground" else "ground_plane", "primitive": "plane",
                          "center": _plain([0.5 * (lo_g[0] + hi_g[0]), 0.5 * (lo_g[1] + hi_g[1]), z]),
                          "size": _plain(hi_g - lo_g), "resolution": [1, 1], "material": "ground"})
    # the camera: the mesh and its shadow's box, from the front right, a little above
    box_lo = np.array([min(lo[0], lo[0] + shift[0]), min(lo[1], lo[1] + shift[1]), lo[2]])
    box_hi = np.array([max(hi[0], hi[0] + shift[0]), max(hi[1], hi[1] + shift[1]), hi[2]])
    look = 0.5 * (box_lo + box_hi)
    radius = 0.5 * float(np.linalg.norm(box_hi - box_lo))
    dist = 1.15 * radius / math.sin(math.radians(CAMERA_FOV / 2))
    eye = look + dist * _direction(CAMERA_ELEVATION, CAMERA_AZIMUTH)
    camera = {"eye": _plain(eye), "look_at": _plain(look), "up": [0.0, 0.0, 1.0], "fov": CAMERA_FOV,
              "width": CAMERA_SIZE[0], "height": CAMERA_SIZE[1]}
    tables = {"scene": {"name": path.stem,
                        "description": f"{path.name}{' on a ground plane' if ground else ''} under a disk light "
                                       "(placed by lbviz: scene_for_mesh)",
                        "ambient": [0.05, 0.05, 0.055], "background": [0.55, 0.62, 0.72]},
              "materials": materials, "meshes": meshes, "lights": [light], "camera": camera}
    return SceneDocument(tables, str(path), path.stem)


def scene_for_mesh(path, ground=True):
    """A working :class:`~.scene.Scene` around a bare mesh file: :func:`mesh_document`'s, built by the loader."""
    return mesh_document(path, ground=ground).scene()


def _materials(tables):
    from .scene import Material

    return {k: Material(name=k, **{key: tuple(v) if isinstance(v, list) else v for key, v in t.items()})
            for k, t in tables.items()}


# -------------------------------------------------------------------- lights
def _frame_values(light):
    """(center, aim, up or None) that rebuild ``light``'s frame bit for bit, or None when none is known."""
    candidates = []
    if light.frame_given is not None:
        candidates.append(light.frame_given)
    candidates.append((light.center, light.center + light.w, light.v))
    for c, a, up in candidates:
        if not np.array_equal(c, light.center):
            continue
        try:
            u, v, w = light_frame(c, a, up)
        except SceneError:
            continue
        if np.array_equal(u, light.u) and np.array_equal(v, light.v) and np.array_equal(w, light.w):
            return c, a, up
    return None


def _luxels(light):
    gx, gy = light.grid
    return int(gx) if gx == gy else [int(gx), int(gy)]


def _sample_keys(light, t):
    """Into table ``t``: the keys of the light's samples that differ from the loader's defaults (pattern,
    seed, intensity and transmission tables)."""
    if light.pattern != "grid":
        t["pattern"] = light.pattern
    if light.seed != 0:
        t["seed"] = int(light.seed)
    if light.intensity is not None:
        t["intensity"] = _plain(light.intensity)
    if light.transmission is not None:
        t["transmission"] = _plain(light.transmission)


def _colour_keys(light, t):
    """Into table ``t``: the light's colour keys (temperature, illuminant, power) that it was given."""
    for name, key in (("temperature", "color_temperature"), ("illuminant", "illuminant"), ("power", "power")):
        if name in light.color:
            t[key] = _plain(light.color[name])


def light_table(light, mask_file=None, index=0, mask_now=None):
    """The ``[[lights]]`` table that the loader builds back into ``light``, field for field.

    ``mask_file``: the mask file of a mask light (absolute, or relative to where the table will be read);
    ``mask_now``: where that file can be read now, if elsewhere (a temporary file about to be renamed).
    Raises :class:`SceneError` when no table would (a light whose frame was not made from a centre and an
    aim, a mask light without its file).
    """
    where = f"lights[{index}]"
    if light.is_distant:
        return _distant_table(light, index)
    frame = _frame_values(light)
    if frame is None:
        raise SceneError("<writer>", where, f"light {light.name!r}: no centre, aim and up rebuild its frame exactly")
    center, aim, up = frame
    t = {"name": light.name}
    point = (light.shape == "disk" and light.radius == 0.0 and light.grid == (1, 1) and light.pattern == "grid"
             and light.seed == 0 and light.intensity is None and light.transmission is None and up is None)
    t["shape"] = "point" if point else light.shape
    t["center"], t["aim"] = _plain(center), _plain(aim)
    if not point:
        if up is not None:
            t["up"] = _plain(up)
        wd, ht = given_size(light)
        if light.shape == "disk":
            t["radius"], t["luxels"] = float(light.radius), _luxels(light)
        elif light.shape == "rectangle":
            t["width"], t["height"], t["luxels"] = wd, ht, _luxels(light)
        elif light.shape == "polygon":
            t["vertices"], t["luxels"] = _plain(light.outline), _luxels(light)
        elif light.shape == "mask":
            if mask_file is None:
                raise SceneError("<writer>", f"{where}.mask", f"mask light {light.name!r}: its mask file is not known")
            t["mask"] = str(mask_file)
            sizes = [{"width": wd, "height": ht}]
            if light.radius is not None:
                sizes.insert(0, {"radius": float(light.radius)})
        _sample_keys(light, t)
    _colour_keys(light, t)
    if light.attenuation != "none":
        t["attenuation"] = light.attenuation
        if light.attenuation == "spot":
            t["spot_angle"], t["spot_softness"] = float(light.spot_angle), float(light.spot_softness)
    if light.shape != "mask" or point:
        sizes = [{}]
    for size in sizes:  # a mask's radius where it gives this very grid (as scene files usually say), else its sizes
        table = _insert_after(t, "mask", size)
        check = table if mask_now is None else {**table, "mask": str(mask_now)}
        differs = light_differences(light, light_from_table(check, "<writer>", Path.cwd(), aim, index))
        if not differs:
            return table
    raise SceneError("<writer>", where, f"light {light.name!r} would not load back identically "
                     f"(it differs in {', '.join(differs)})")


def _distant_table(light, index):
    """The ``[[lights]]`` table of a distant light (:meth:`AreaLight.distant`), checked to load back."""
    direction, _, up = light.frame_given
    t = {"name": light.name, "shape": "distant", "direction": _plain(direction),
         "angular_diameter": float(light.angular_diameter), "luxels": _luxels(light)}
    if up is not None:
        t["up"] = _plain(up)
    _sample_keys(light, t)
    _colour_keys(light, t)
    differs = light_differences(light, light_from_table(t, "<writer>", Path.cwd(), np.zeros(3), index))
    if differs:
        raise SceneError("<writer>", f"lights[{index}]", f"light {light.name!r} would not load back identically "
                         f"(it differs in {', '.join(differs)})")
    return t


def _insert_after(table, key, extra):
    """``table`` with ``extra``'s items right after ``key`` (at the end when absent)."""
    if not extra:
        return dict(table)
    out = {}
    for k, v in table.items():
        out[k] = v
        if k == key:
            out.update(extra)
    out.update({k: v for k, v in extra.items() if k not in out})
    return out


def light_differences(a, b):
    """The fields in which lights ``a`` and ``b`` differ, bit for bit (``frame_given`` and ``source``
    bookkeeping aside)."""
    out = []
    for f in dataclasses.fields(a):
        if f.name == "frame_given":
            continue
        x, y = getattr(a, f.name), getattr(b, f.name)
        if isinstance(x, np.ndarray) or isinstance(y, np.ndarray):
            same = x is not None and y is not None and np.shape(x) == np.shape(y) and np.array_equal(x, y)
        else:
            same = x == y
        if not same:
            out.append(f.name)
    return out


def _mask_file(light, tables):
    """A mask file among the document's lights holding ``light``'s mask, or None."""
    for t in tables:
        path = t.get("mask") if isinstance(t, dict) else None
        if isinstance(path, str):
            try:
                if np.array_equal(load_mask(path), light.mask):
                    return path
            except SceneError:
                continue
    return None


# -------------------------------------------------------------------- saving
def scene_tables(scene, document, folder=None, mask_files=None):
    """The tables of the scene file that rebuilds ``scene``: ``document``'s, with ``scene``'s lights.

    Parameters
    ----------
    scene : Scene
        The scene to write: its meshes are ``document``'s ``[[meshes]]`` (one table each, in order), its
        lights anything :func:`light_table` can write.
    document : SceneDocument
    folder : path, optional
        Where the file will be: paths are written relative to it (absolute where they cannot be).
    mask_files : dict, optional
        Light index -> ``(file, readable_now)`` for mask lights whose file the document does not have
        (:func:`save_scene` writes one beside the scene).
    """
    t = document.tables
    meshes = list(t.get("meshes", []))
    if len(meshes) != len(scene.meshes):
        raise SceneError(document.source, "meshes", f"the scene has {len(scene.meshes)} meshes but the document "
                         f"{len(meshes)} tables: they must be the same meshes")
    info = dict(t.get("scene", {}))
    info["name"] = scene.name
    out = {"scene": info}
    if t.get("materials"):
        out["materials"] = t["materials"]
    out["meshes"] = [_relative(m, _MESH_PATHS, folder) for m in meshes]
    source_lights = [x for x in t.get("lights", []) if isinstance(x, dict)]
    lights = []
    for k, light in enumerate(scene.lights):
        mask = now = None
        if light.shape == "mask":
            mask, now = (mask_files or {}).get(k) or (_mask_file(light, source_lights), None)
        lights.append(_relative(light_table(light, mask, k, now), _LIGHT_PATHS, folder))
    if lights:
        out["lights"] = lights
    for key in ("camera", "site"):
        if key in t:
            out[key] = t[key]
    return out


def _relative(table, keys, folder):
    out = dict(table)
    if folder is None:
        return out
    folder = Path(folder).resolve()
    for key in keys:
        if isinstance(out.get(key), str):
            target = Path(out[key]).resolve()
            try:  # relative where the two share a folder below the file system's root, else absolute
                shared = Path(os.path.commonpath([target, folder]))
                out[key] = (Path(os.path.relpath(target, folder)).as_posix() if shared != Path(shared.anchor)
                            else str(target))
            except ValueError:  # another drive (Windows)
                out[key] = str(target)
    return out


def save_scene(path, scene, document):
    """Write ``scene`` (made from ``document``, its lights perhaps edited) as a scene file at ``path``.

    The file references mesh, patch and mask files relative to its folder; a mask light whose mask file
    the document lacks gets one beside it (``<stem>_<light>_mask.txt``).  Written atomically; every light
    is checked to load back identically first (:func:`light_table`).

    Returns
    -------
    pathlib.Path
        The file written.
    """
    from ..io import atomic_paths

    path = Path(path)
    if path.suffix.lower() != ".toml":
        raise SceneError(str(path), "", "a scene file is saved as .toml")
    source_lights = [x for x in document.tables.get("lights", []) if isinstance(x, dict)]
    extra = {}
    for k, light in enumerate(scene.lights):
        if light.shape == "mask" and _mask_file(light, source_lights) is None:
            safe = re.sub(r"[^A-Za-z0-9_-]+", "_", light.name) or f"light{k}"
            extra[k] = path.parent.resolve() / f"{path.stem}_{safe}_mask.txt"
    targets = [path] + list(extra.values())
    with atomic_paths(*targets) as tmps:
        for k, tmp in zip(extra, tmps[1:]):
            rows = np.asarray(scene.lights[k].mask)[::-1]  # the file's top row is +v
            Path(tmp).write_text("\n".join("".join("1" if b else "0" for b in row) for row in rows) + "\n")
        text = dumps(scene_tables(scene, document, path.parent,
                                  {k: (extra[k], tmp) for k, tmp in zip(extra, tmps[1:])}))
        Path(tmps[0]).write_text(f"# written by lbviz (lightbuffer_viz.scene.writer.save_scene) from "
                                 f"{document.source}\n\n{text}", encoding="utf-8")
    return path


# ---------------------------------------------------------------------- TOML
def _plain(value):
    """numpy scalars and arrays, tuples -> plain Python numbers and lists (what TOML writes), in nested dicts too."""
    if isinstance(value, dict):
        return {k: _plain(v) for k, v in value.items()}
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.bool_):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, np.floating):
        return float(value)
    return value


def dumps(tables):
    """TOML text of ``tables`` (nested dicts, lists, numbers, strings, booleans; numpy values too) that
    :mod:`tomllib` reads back to equal values (floats as the shortest text that is the same double).

    Parameters
    ----------
    tables : dict
        The document's tables.

    Returns
    -------
    str
        The TOML text, written by ``tomli_w`` (the TOML writer of the ``tomllib`` family).
    """
    import tomli_w

    return tomli_w.dumps(_plain(tables))


__all__ = ["MESH_SUFFIXES", "SceneDocument", "dumps", "light_differences", "light_table", "mesh_document", "mesh_table",
           "placed_light", "read_document", "read_mesh", "save_scene", "scene_for_mesh", "scene_tables"]
