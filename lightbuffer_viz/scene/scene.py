"""Materials, camera and the scene that holds meshes and lights (plain, validated data)."""

from dataclasses import dataclass, field

import numpy as np

from .. import config
from ..errors import SceneError
from . import reprs
from .light import AreaLight
from .mesh import Mesh
from .site import Site
from .validate import integer, number, vec3


@dataclass
class Material:
    """Phong material: diffuse and specular RGB in [0, 1] (linear), specular exponent.

    Parameters
    ----------
    name : str, default "default"
        The material's name (its key in the scene's materials).
    diffuse : (3,) tuple of float, default (0.8, 0.8, 0.8)
        Diffuse reflectance, linear RGB in [0, 1].
    specular : (3,) tuple of float, default (0, 0, 0)
        Specular reflectance, linear RGB in [0, 1] (0: diffuse only; the shading skips the power).
    shininess : float, default 1.0
        The Phong exponent, > 0.
    """

    name: str = "default"
    diffuse: tuple = (0.8, 0.8, 0.8)
    specular: tuple = (0.0, 0.0, 0.0)
    shininess: float = 1.0


@dataclass
class Camera:
    """Perspective camera: eye, look-at point, up vector, vertical field of view (degrees), image size.

    Validated when made (here only: the loader and the renderer rely on it).

    Parameters
    ----------
    eye : (3,) tuple of float, default (0, -10, 5)
        The eye's position (world coordinates); kept as a tuple of floats.
    look_at : (3,) tuple of float, default (0, 0, 0)
        The point looked at, off the eye.
    up : (3,) tuple of float, default (0, 0, 1)
        Up direction, not parallel to the view direction (:data:`config.CAMERA_UP_SINE`).
    fov : float, default 30.0
        Vertical field of view, 1 to 170 degrees.
    width, height : int, default 512
        Image size in pixels, integers from 1 to :data:`config.MAX_IMAGE_SIDE`.

    Raises
    ------
    SceneError
        For each problem, naming the field (``camera.up``): ``eye``, ``look_at`` and ``up`` not finite
        3-vectors, ``look_at`` on the eye, ``up`` parallel to the view direction, ``fov``, ``width`` or
        ``height`` out of range.

    Examples
    --------
    >>> try:
    ...     Camera(eye=(0, 0, 5), look_at=(0, 0, 0), up=(0, 0, 1))
    ... except SceneError as e:
    ...     print(e.field)
    camera.up
    """

    eye: tuple = (0.0, -10.0, 5.0)
    look_at: tuple = (0.0, 0.0, 0.0)
    up: tuple = (0.0, 0.0, 1.0)
    fov: float = 30.0
    width: int = 512
    height: int = 512

    def __post_init__(self):
        source = "<arrays>"  # the loader names its file in what it re-raises
        eye, look_at, up = (vec3(getattr(self, key), source, f"camera.{key}") for key in ("eye", "look_at", "up"))
        view = look_at - eye
        if not np.linalg.norm(view) > 0:
            raise SceneError(source, "camera.look_at", "must differ from the camera's eye")
        if not np.linalg.norm(np.cross(view, up)) > config.CAMERA_UP_SINE * np.linalg.norm(view) * np.linalg.norm(up):
            raise SceneError(source, "camera.up",
                             "must be non-zero and not parallel to the view direction (look_at - eye)")
        self.eye, self.look_at, self.up = (tuple(v.tolist()) for v in (eye, look_at, up))
        self.fov = number(self.fov, source, "camera.fov", 1, 170)
        self.width = integer(self.width, source, "camera.width", 1, config.MAX_IMAGE_SIDE)
        self.height = integer(self.height, source, "camera.height", 1, config.MAX_IMAGE_SIDE)


def default_camera(scene: "Scene") -> Camera:
    """A camera looking at the scene's centre from above and in front, 512 x 512.

    Parameters
    ----------
    scene : Scene
        The scene; the camera frames its meshes (:attr:`Scene.center`, :attr:`Scene.geometry_size`).

    Returns
    -------
    Camera
        Field of view 40 degrees, up +z.
    """
    c, d = scene.center, scene.geometry_size
    eye = c + d * np.array([0.45, -0.85, 0.6])
    return Camera(eye=tuple(eye), look_at=tuple(c), up=(0.0, 0.0, 1.0), fov=40.0, width=512, height=512)


@dataclass(eq=False)
class Scene:
    """Meshes, lights, materials and an optional camera.

    Validated when made: every problem a :class:`~lightbuffer_viz.errors.SceneError` naming the field.

    Parameters
    ----------
    meshes : list of Mesh
        At least one mesh with faces; coordinates within ``config.MAX_COORDINATE``.
    lights : list of AreaLight
        Zero or more lights, none facing away from the whole scene (:meth:`check_light`).
    materials : dict of str to Material, optional
        Named materials (``"default"`` is added when missing); every mesh's material must be here.
    camera : Camera, optional
        The camera of renders (default: :func:`default_camera`).
    name : str, default "scene"
        The scene's name.
    description : str, default ""
        One line about it.
    source : str, default "<arrays>"
        The file it comes from, for errors.
    ambient : (3,) tuple of float, default (0.03, 0.03, 0.03)
        Linear RGB ambient light, multiplied by each material's diffuse colour (for renderers).
    background : (3,) tuple of float, default (1, 1, 1)
        Linear RGB of pixels that see no surface (for renderers).
    site : Site, optional
        Where the scene is on Earth and where north is (a scene file's ``[site]``,
        :class:`~lightbuffer_viz.scene.site.Site`); sun studies read it.

    Raises
    ------
    SceneError
        When ``meshes`` or ``lights`` is not a list of them, there are no triangles, a coordinate or the
        scene's size is out of range, a material is unknown, or a light faces away from the scene.

    Examples
    --------
    >>> from lightbuffer_viz import Scene, AreaLight
    >>> from lightbuffer_viz.scene.primitives import plane
    >>> s = Scene([plane(size=(4, 4))], [AreaLight.disk((0, 0, 5), (0, 0, 0), 0.5)])
    >>> s.n_triangles
    2
    """

    meshes: list
    lights: list
    materials: dict = field(default_factory=dict)
    camera: Camera | None = None
    name: str = "scene"
    description: str = ""
    source: str = "<arrays>"
    ambient: tuple = (0.03, 0.03, 0.03)  # linear RGB ambient light (multiplied by each material's diffuse)
    background: tuple = (1.0, 1.0, 1.0)  # linear RGB of pixels that see no surface
    site: Site | None = None  # where on Earth ([site]; sun studies)

    def __post_init__(self):
        def a(t):
            return f"an {t.__name__}" if t.__name__[0].lower() in "aeiou" else f"a {t.__name__}"

        for name, one, kind in (("meshes", "mesh", Mesh), ("lights", "light", AreaLight)):
            value = getattr(self, name)
            if isinstance(value, (kind, str, bytes, dict)) or not hasattr(value, "__iter__"):
                hint = f" (a single one goes in a list: [{one}])" if isinstance(value, kind) else ""
                raise SceneError(self.source, name, f"expected a list of {kind.__name__}, got {a(type(value))}{hint}")
            items = list(value)
            for k, m in enumerate(items):
                if not isinstance(m, kind):
                    raise SceneError(self.source, f"{name}[{k}]", f"expected {a(kind)}, got {a(type(m))} ({m!r:.40})")
            setattr(self, name, items)
        if not self.meshes or sum(m.n_faces for m in self.meshes) == 0:
            raise SceneError(self.source, "meshes", "the scene has no triangles; at least one mesh with faces is required")
        for k, m in enumerate(self.meshes):
            big = float(np.abs(m.vertices).max()) if m.n_vertices else 0.0
            if not big <= config.MAX_COORDINATE:
                raise SceneError(self.source, f"meshes[{k}]", f"mesh {m.name!r} has a coordinate of {big:.3g}; "
                                 f"supported: within +-{config.MAX_COORDINATE:g} (scale the scene's units)")
        diag = self.geometry_size
        if not diag >= config.MIN_LENGTH:
            raise SceneError(self.source, "meshes", f"the meshes span {diag:.3g}; supported: at least "
                             f"{config.MIN_LENGTH:g} (scale the scene's units)")
        self.materials = dict(self.materials)
        self.materials.setdefault("default", Material())
        for m in self.meshes:
            if m.material not in self.materials:
                raise SceneError(self.source, f"mesh {m.name!r}.material",
                                 f"unknown material {m.material!r}; defined: {', '.join(sorted(self.materials))}")
        for k in range(len(self.lights)):
            self.check_light(k)
        if self.site is not None and not isinstance(self.site, Site):
            raise SceneError(self.source, "site", f"expected a Site, got {a(type(self.site))}")

    def __repr__(self):
        lo, hi = self.bounds(with_lights=False)
        rows = [("source", self.source), ("meshes", f"{len(self.meshes)} ({self.n_triangles:,} triangles)")]
        rows += [("", repr(m)[5:]) for m in self.meshes[:8]]
        if len(self.meshes) > 8:
            rows.append(("", f"... and {len(self.meshes) - 8} more"))
        rows.append(("lights", str(len(self.lights))))
        rows += [("", repr(x)[10:]) for x in self.lights]
        rows.append(("materials", ", ".join(sorted(self.materials))))
        if self.camera is not None:
            c = self.camera
            rows.append(("camera", f"{c.width} x {c.height}, eye {reprs.vec(c.eye)}, "
                                   f"looking at {reprs.vec(c.look_at)}, "
                                   f"fov {c.fov:g} deg"))
        rows.append(("bounds", f"{reprs.bounds(lo, hi)} (size {self.size:.4g}, with the lights)"))
        return reprs.table(f"Scene {self.name!r}", rows)

    def check_light(self, k: int) -> None:
        """Refuse a light that faces away from the whole scene (every vertex behind its plane).

        Geometry beside or behind a light is fine (a lamp in a room): parts
        behind its plane cannot shadow anything it lights, and parts near its
        plane go to the light buffer's near window.

        Parameters
        ----------
        k : int
            Index of the light in ``lights``.

        Raises
        ------
        SceneError
            When no mesh has a vertex ahead of the light's plane (by more than a tolerance of the mesh's own
            size).
        """
        light = self.lights[k]
        if light.is_distant:  # at infinity: every vertex is in front of it
            return
        # each mesh against a tolerance of its own size (a far, unrelated mesh must not change the verdict)
        ahead = [float(((m.vertices - light.center) @ light.w).max()) > config.MIN_CASTER_DEPTH * _diagonal(m.vertices)
                 for m in self.meshes if m.n_vertices]
        if not any(ahead):
            raise SceneError(self.source, f"lights[{k}].aim",
                             f"light {light.name!r} faces away from the scene: every vertex is behind its plane; "
                             "aim it at the scene (e.g. aim = the scene centre)")

    # ----------------------------------------------------------------- queries
    @property
    def n_triangles(self) -> int:
        """Number of triangles over all meshes."""
        return sum(m.n_faces for m in self.meshes)

    def bounds(self, with_lights: bool = True) -> np.ndarray:
        """(2, 3) bounding box of the meshes (and of the finite lights' outlines).

        Parameters
        ----------
        with_lights : bool, default True
            Include the lights' outlines.

        Returns
        -------
        (2, 3) float64 ndarray
            The min and max corners (world coordinates).
        """
        pts = [m.bounds() for m in self.meshes if m.n_vertices]
        if with_lights:
            pts += [light.outline_world(16) for light in self.lights if not light.is_distant]
        allp = np.vstack(pts)
        return np.stack([allp.min(0), allp.max(0)])

    @property
    def geometry_size(self) -> float:
        """Length of the meshes' bounding-box diagonal, without the lights.

        At least ``config.MIN_LENGTH``, checked when the scene is made: what views frame and what field edge
        lengths follow, so a far light changes neither.
        """
        b = self.bounds(with_lights=False)
        return float(np.linalg.norm(b[1] - b[0]))

    @property
    def size(self) -> float:
        """Length of the bounding box diagonal (meshes and lights): the scale of every tolerance."""
        b = self.bounds()
        d = float(np.linalg.norm(b[1] - b[0]))
        return d if d > 0 else 1.0

    def receiver_offsets(self) -> np.ndarray:
        """(M,) float64: per mesh, how far receiver points are lifted off it (:func:`receiver_offset`).

        Returns
        -------
        (M,) float64 ndarray
            Scene units, one per mesh (receiving or not).
        """
        return np.array([receiver_offset(m.vertices) for m in self.meshes])

    @property
    def center(self) -> np.ndarray:
        """The centre of the meshes' bounding box (without the lights), (3,) float64."""
        b = self.bounds(with_lights=False)
        return 0.5 * (b[0] + b[1])

    def caster_triangles(self) -> tuple[np.ndarray, np.ndarray]:
        """(T, 3, 3) float64 triangles of the meshes that cast shadows, and (T,) int32 mesh index.

        Returns
        -------
        triangles : (T, 3, 3) float64 ndarray
            The casting meshes' triangles, in mesh order (world coordinates).
        mesh : (T,) int32 ndarray
            The index in ``meshes`` of each triangle's mesh.
        """
        tris, ids = [], []
        for k, m in enumerate(self.meshes):
            if m.casts_shadows and m.n_faces:
                tris.append(m.triangles())
                ids.append(np.full(m.n_faces, k, np.int32))
        if not tris:
            return np.zeros((0, 3, 3)), np.zeros(0, np.int32)
        return np.concatenate(tris), np.concatenate(ids)

    def caster_mesh(self) -> tuple[np.ndarray, np.ndarray]:
        """The casting meshes as one mesh, triangles in :meth:`caster_triangles` order.

        Returns
        -------
        vertices : (V, 3) float64 ndarray
            The casting meshes' vertices (world coordinates).
        faces : (T, 3) int64 ndarray
            Their faces, indices into ``vertices``.
        """
        verts, faces, base = [], [], 0
        for m in self.meshes:
            if m.casts_shadows and m.n_faces:
                verts.append(m.vertices)
                faces.append(np.asarray(m.faces, np.int64) + base)
                base += m.n_vertices
        if not verts:
            return np.zeros((0, 3)), np.zeros((0, 3), np.int64)
        return np.concatenate(verts), np.concatenate(faces)

    def receivers(self) -> list[int]:
        """Indices of the meshes that receive shadows.

        Returns
        -------
        list of int
            Indices into ``meshes``, in order.
        """
        return [k for k, m in enumerate(self.meshes) if m.receives_shadows]

    def light(self, index: int | str) -> AreaLight:
        """The light at ``index`` (an int or a light name), with a clear error otherwise.

        Parameters
        ----------
        index : int or str
            The light's index in ``lights``, or its name.

        Returns
        -------
        AreaLight
            The light.

        Raises
        ------
        SceneError
            For an unknown name, an index out of range (or not an integer), or a scene without lights.
        """
        if isinstance(index, str):
            for light in self.lights:
                if light.name == index:
                    return light
            raise SceneError(self.source, "light", f"no light named {index!r}; lights: "
                             f"{', '.join(repr(x.name) for x in self.lights) or 'none'}")
        if not self.lights:
            raise SceneError(self.source, "lights", "the scene has no light")
        if isinstance(index, bool) or not isinstance(index, (int, np.integer)) or not 0 <= index < len(self.lights):
            raise SceneError(self.source, "light", f"light index must be 0..{len(self.lights) - 1}, got {index!r}")
        return self.lights[int(index)]


def _diagonal(vertices):
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    return float(np.linalg.norm(v.max(axis=0) - v.min(axis=0))) if len(v) else 0.0


def receiver_offset(vertices: "np.typing.ArrayLike") -> float:
    """Distance (scene units) receiver points on a surface are lifted along its normals.

    ``config.RECEIVER_OFFSET`` times the surface's *own* bounding diagonal,
    so a far, unrelated object added to the scene changes nothing here; and
    never less than 1e-10 of its largest coordinate, well above rounding
    (~1e-16 of it) for a surface far from the origin.

    Parameters
    ----------
    vertices : (N, 3) array_like of float
        The surface's vertices (world coordinates).

    Returns
    -------
    float
        The offset (0.0 for no vertices).
    """
    v = np.asarray(vertices, np.float64).reshape(-1, 3)
    if len(v) == 0:
        return 0.0
    diag = _diagonal(v)
    floor = 1e-10 * float(np.abs(v).max())
    return max(config.RECEIVER_OFFSET * diag, floor) or config.RECEIVER_OFFSET


def sample_receivers(scene: Scene, n: int, seed: int = 0, offset: float | None = None) -> np.ndarray:
    """(n, 3) points uniform by area on the receiving meshes, offset along their face normal.

    The plan measures its candidate triangles per point on such a sample; the benchmarks and tests
    query them.

    Parameters
    ----------
    scene : Scene
        The scene; it needs a receiving mesh with area.
    n : int
        Number of points.
    seed : int, default 0
        Seed of the random generator.
    offset : float, optional
        Scene units; replaces each receiving mesh's own :func:`receiver_offset`.

    Returns
    -------
    (n, 3) float64 ndarray
        The points (world coordinates).
    """
    rng = np.random.default_rng(seed)
    tris, normals, lift = [], [], []
    own = scene.receiver_offsets()
    for k in scene.receivers():
        m = scene.meshes[k]
        tris.append(m.triangles())
        normals.append(m.face_normals())
        lift.append(np.full(m.n_faces, own[k]))
    tris, normals, lift = np.concatenate(tris), np.concatenate(normals), np.concatenate(lift)
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    pick = rng.choice(len(tris), size=n, p=area / area.sum())
    r1, r2 = rng.random(n), rng.random(n)
    s = np.sqrt(r1)
    bary = np.stack([1 - s, s * (1 - r2), s * r2], 1)
    pts = np.einsum("nk,nkc->nc", bary, tris[pick])
    off = lift[pick, None] if offset is None else offset  # each receiving mesh's own offset by default
    return pts + off * normals[pick]
