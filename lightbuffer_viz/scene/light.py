"""Planar area lights discretised into luxels (Fossum & Fussell §3.1).

A light has a centre ``c``, a unit *light vector* ``w`` (from ``c`` toward
its aim point, normally the scene centre) and orthonormal ``u, v`` spanning
the light plane (``u x v = w``).  Its shape (disk, rectangle, polygon or an
explicit mask) is rasterised onto a ``gx x gy`` grid of cells covering the
shape's bounding rectangle in ``(u, v)``; a cell is a *luxel* when its centre
lies inside the shape (or its mask bit is set).  Each luxel is sampled at one
point: the cell centre (``pattern="grid"``) or one seeded uniform point of
the cell inside the shape (``pattern="jittered"``).

Luxel order (used by :meth:`AreaLight.luxel_positions` and by
``visible_luxels``): row-major over the grid, rows ``j = 0..gy-1`` along
``+v`` (from the rectangle's ``v``-minimum), columns ``i = 0..gx-1`` along
``+u``, skipping cells that are not luxels.  Grid row ``j`` is one ``uint64``
in the engine, with bit ``i`` for column ``i``.
"""

from . import reprs
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .. import config
from ..errors import SceneError
from .validate import integer, number, positive, real_array, vec3

PATTERNS = ("grid", "jittered")
#: the shapes a light may have (the loader's [[lights]] shape = ...)
SHAPES = ("disk", "rectangle", "polygon", "mask", "point", "distant")
#: a distant light's angular diameter must be below this (degrees): its luxels are tangent coordinates
#: ``tan`` of the angle off its direction, which stay well conditioned far below 90 degrees
MAX_ANGULAR_DIAMETER = 30.0
#: how a light's intensity falls off with the point lit (the paper's "attenuation factor", §4;
#: see :mod:`lightbuffer_viz.engine.shading`)
ATTENUATIONS = ("none", "inverse_square", "spot")


def light_frame(center: "np.typing.ArrayLike", aim: "np.typing.ArrayLike", up: "np.typing.ArrayLike | None" = None,
                source: str = "<arrays>", field: str = "light") -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Orthonormal light frame ``(u, v, w)`` for a light at ``center`` aimed at ``aim``.

    ``v`` is ``up`` projected onto the light plane (default: world +z, or +y
    when the light looks along z), ``u = v x w``.

    Parameters
    ----------
    center : (3,) array_like of float
        The light's centre (world coordinates).
    aim : (3,) array_like of float
        The point it is aimed at: ``w`` points from ``center`` toward it.
    up : (3,) array_like of float, optional
        The light's up direction (default: world +z, or +y when the light looks along z).
    source, field : str
        Where the light comes from (file and dotted field), for errors.

    Returns
    -------
    u, v, w : (3,) float64 ndarray
        The frame: unit vectors with ``u x v = w``.

    Raises
    ------
    SceneError
        When ``aim`` equals ``center``, ``up`` is parallel to the light vector, or a vector is not three
        finite numbers.
    """
    c, a = vec3(center, source, f"{field}.center"), vec3(aim, source, f"{field}.aim")
    w = a - c
    n = np.linalg.norm(w)
    if not n > 0:
        raise SceneError(source, f"{field}.aim", "must differ from the light's center (it sets the light vector)")
    w = w / n
    if up is None:
        up = np.array([0.0, 0.0, 1.0]) if abs(w[2]) < 0.99 else np.array([0.0, 1.0, 0.0])
    up = vec3(up, source, f"{field}.up")
    v = up - np.dot(up, w) * w
    if not np.linalg.norm(v) > 1e-9 * max(np.linalg.norm(up), 1e-300):
        raise SceneError(source, f"{field}.up", "must not be parallel to the light vector")
    v /= np.linalg.norm(v)
    u = np.cross(v, w)
    return u, v, w


def _in_disk(r):
    """The cell-centre test of a disk of radius ``r`` (disk lights; distant lights in tangent coordinates):
    ``x^2 + y^2 <= r^2 (1 + DISK_EDGE_SLACK)``."""
    def inside(x, y):
        return x * x + y * y <= r * r * (1 + config.DISK_EDGE_SLACK)
    return inside


@dataclass(eq=False)
class AreaLight:
    """A planar light made of luxels.

    Build it with :meth:`disk`, :meth:`rectangle`, :meth:`polygon`, :meth:`from_mask`, :meth:`point` or
    :meth:`distant` (a light at infinity);
    the constructors validate their arguments, and the fields below are what they fill in.

    Parameters
    ----------
    center : (3,) float64 ndarray
        The light's centre (world coordinates).
    u, v, w : (3,) float64 ndarray
        Light frame; ``w`` is the light vector.
    shape : str
        One of :data:`SHAPES` but ``"point"`` (a point light is a disk of radius 0).
    cell_origin : (2,) float64 ndarray
        ``(x0, y0)``: light-plane coordinates (along ``u``, ``v``; scene units)
        of the grid's lower-left corner.
    cell_size : (2,) float64 ndarray
        ``(dx, dy)`` of one grid cell (scene units; 0 for a point light).
    mask : (gy, gx) bool ndarray
        Which cells are luxels.
    samples : (gy, gx, 2) float64 ndarray
        Light-plane ``(x, y)`` of each cell's sample point.
    intensity : (gy, gx) float64 ndarray or None
        Relative luxel intensities (non-homogeneous light); None = uniform.
    pattern : {"grid", "jittered"}
        Sample points at the cell centres, or one seeded uniform point of each cell inside the shape.
    seed : int
        Seed of the jittered pattern.
    name : str
        The light's name.
    outline : (K, 2) float64 ndarray or None
        A polygon light's vertices in light-plane coordinates; None for other shapes.
    radius : float or None
        A disk's radius; a mask light's equal-area radius (None when its cells are not square).
    color : dict
        Appearance for renderers: ``"temperature"`` (K) or ``"illuminant"``
        (a CIE name), ``"power"`` (see :func:`lightbuffer_viz.colour.light_rgb`).
    attenuation : str
        One of :data:`ATTENUATIONS`: ``"none"``, ``"inverse_square"`` (the
        renderer picks the reference distance at which the factor is 1) or
        ``"spot"`` (a cone about ``w``).  Shading only: occlusion ignores it.
    spot_angle : float
        Outer half-angle of the spot cone, degrees, ``0 < spot_angle < 90``.
    spot_softness : float
        Degrees over which a spot fades out, ``0 <= spot_softness <= spot_angle``:
        full intensity inside ``spot_angle - spot_softness``, none outside ``spot_angle``.
    transmission : (gy, gx) float64 ndarray or None
        Window transmission in [0, 1] per luxel; None = an open window.
    direction : (3,) float64 ndarray or None
        A distant light's unit direction *toward* the light (``w = -direction``); None for a finite light.
        A distant light's ``center`` is the origin, a placeholder: the engine puts its frame's origin
        beyond the scene along ``direction`` (docs/design.md §14), and its luxel coordinates
        (``cell_origin``, ``cell_size``, ``samples``, ``radius``) are tangent coordinates ``τ``, not
        scene units.
    angular_diameter : float or None
        A distant light's angular diameter in degrees; None for a finite light.
    frame_given : tuple or None
        ``(center, aim, up)`` as given when the frame was made (``up`` None for the default), so a scene
        writer can write back the very values that rebuild this frame (:func:`light_frame` of them);
        None for a light made otherwise.  Only a record: the frame is ``center, u, v, w``.
    """

    center: np.ndarray
    u: np.ndarray
    v: np.ndarray
    w: np.ndarray
    shape: str
    cell_origin: np.ndarray
    cell_size: np.ndarray
    mask: np.ndarray
    samples: np.ndarray
    intensity: np.ndarray | None = None
    pattern: str = "grid"
    seed: int = 0
    name: str = "light"
    outline: np.ndarray | None = field(default=None, repr=False)  # (K, 2) polygon / None
    radius: float | None = None
    color: dict = field(default_factory=dict)  # appearance (colour temperature, power...) for renderers
    attenuation: str = "none"  # one of ATTENUATIONS (shading only)
    spot_angle: float = 30.0  # outer half-angle of a spot, degrees
    spot_softness: float = 5.0  # degrees; inner half-angle = spot_angle - spot_softness
    transmission: np.ndarray | None = None  # window transmission per luxel (gy, gx) in [0, 1]
    frame_given: tuple | None = field(default=None, repr=False)  # (center, aim, up) the frame was made from
    direction: np.ndarray | None = None  # a distant light's unit direction toward it; None: a finite light
    angular_diameter: float | None = None  # a distant light's angular diameter, degrees

    # ----------------------------------------------------------- constructors
    @classmethod
    def disk(cls, center: "np.typing.ArrayLike", aim: "np.typing.ArrayLike", radius: float, luxels: int = 16,
             pattern: str = "grid", seed: int = 0, intensity: "np.typing.ArrayLike | None" = None,
             up: "np.typing.ArrayLike | None" = None, name: str = "light", source: str = "<arrays>",
             field: str = "light") -> "AreaLight":
        """A round light of ``radius`` on a ``luxels x luxels`` grid (cell centres inside the circle).

        Parameters
        ----------
        center : (3,) array_like of float
            The light's centre (world coordinates).
        aim : (3,) array_like of float
            The point it faces (sets the light vector ``w``).
        radius : float
            Scene units, >= 0 (0 with ``luxels=1``: a point light).
        luxels : int, default 16
            ``G``: the grid is ``G x G`` cells over the disk's bounding square, 1..64.
        pattern : {"grid", "jittered"}, default "grid"
            Sample at the cell centres, or at one seeded random point of each cell inside the disk.
        seed : int, default 0
            Seed of the jittered pattern.
        intensity : (G, G) array_like of float, optional
            Relative luxel intensities, >= 0 (default uniform).
        up : (3,) array_like of float, optional
            Up direction of the light frame (see :func:`light_frame`).
        name : str, default "light"
            The light's name.
        source, field : str
            Where the light comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            The light.

        Raises
        ------
        SceneError
            For any invalid argument (the message names ``field`` and the key).

        Examples
        --------
        >>> from lightbuffer_viz import AreaLight
        >>> AreaLight.disk((0, 0, 10), (0, 0, 0), 1.0, luxels=8).n_luxels
        52
        """
        r = positive(radius, source, f"{field}.radius", allow_zero=True)
        g = _grid_size(luxels, source, field, square=True)

        return cls._build(center, aim, up, "disk", (-r, r, -r, r), g, _in_disk(r), pattern, seed, intensity,
                          name, source, field, radius=r)

    @classmethod
    def distant(cls, direction: "np.typing.ArrayLike", angular_diameter: float, luxels: int = 16,
                pattern: str = "grid", seed: int = 0, intensity: "np.typing.ArrayLike | None" = None,
                up: "np.typing.ArrayLike | None" = None, name: str = "light", source: str = "<arrays>",
                field: str = "light") -> "AreaLight":
        """A light at infinity seen as a disk of ``angular_diameter`` degrees (the sun: about 0.53).

        Its luxels are directions: luxel ``i`` is the direction ``direction + τ_x u + τ_y v`` (up to
        length), with ``τ`` on the ``luxels x luxels`` grid over the disk ``|τ| <= tan α`` (``α`` half
        the angular diameter) exactly as a disk light's cells lie on its disk (docs/design.md §14: the
        gnomonic map sends the cone of half-angle ``α`` to that disk).  Luxel ``i`` is visible from ``p``
        iff the ray from ``p`` along it hits no triangle.

        Parameters
        ----------
        direction : (3,) array_like of float
            Toward the light (any nonzero length; normalised).  ``w = -direction``.
        angular_diameter : float
            Degrees, ``0 < angular_diameter < MAX_ANGULAR_DIAMETER`` (30).
        luxels : int, default 16
            ``G``: a ``G x G`` grid over the disk's bounding square, 1..64.
        pattern : {"grid", "jittered"}, default "grid"
            Sample at the cell centres, or at one seeded random point of each cell inside the disk.
        seed : int, default 0
            Seed of the jittered pattern.
        intensity : (G, G) array_like of float, optional
            Relative luxel intensities, >= 0 (default uniform; limb darkening, for instance).
        up : (3,) array_like of float, optional
            Up direction of the light frame (see :func:`light_frame`).
        name : str, default "light"
            The light's name.
        source, field : str
            Where the light comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            The light (``shape="distant"``; ``radius`` is ``tan α``, in tangent coordinates).

        Raises
        ------
        SceneError
            For a zero or non-finite direction, an angular diameter outside (0, 30) degrees, or any other
            invalid argument (the message names ``field`` and the key).

        Examples
        --------
        >>> from lightbuffer_viz import AreaLight
        >>> AreaLight.distant((0, 0, 1), 0.53, luxels=8).n_luxels
        52
        """
        s = vec3(direction, source, f"{field}.direction")
        length = float(np.linalg.norm(s))
        if not length > 0.0:
            raise SceneError(source, f"{field}.direction", "must be a nonzero vector (toward the light)")
        s = s / length
        ang = number(angular_diameter, source, f"{field}.angular_diameter")
        if not 0.0 < ang < MAX_ANGULAR_DIAMETER:
            raise SceneError(source, f"{field}.angular_diameter", f"must be > 0 and < {MAX_ANGULAR_DIAMETER:g} "
                             f"(degrees; the sun is about 0.53), got {ang!r}")
        r = float(np.tan(np.radians(ang / 2.0)))
        g = _grid_size(luxels, source, field, square=True)

        light = cls._build(s, np.zeros(3), up, "distant", (-r, r, -r, r), g, _in_disk(r), pattern, seed, intensity,
                           name, source, field, radius=r)
        light.center = np.zeros(3)
        light.direction = s
        light.angular_diameter = ang
        # the direction as given (a writer writes it back: normalising twice may move the last bit)
        light.frame_given = (vec3(direction, source, f"{field}.direction"),) + light.frame_given[1:]
        return light

    @classmethod
    def point(cls, center: "np.typing.ArrayLike", aim: "np.typing.ArrayLike", name: str = "light",
              source: str = "<arrays>", field: str = "light") -> "AreaLight":
        """A point light: one luxel (G = 1) at ``center``; shadows are hard (0 or 1).

        Parameters
        ----------
        center : (3,) array_like of float
            The light's position (world coordinates).
        aim : (3,) array_like of float
            The point it faces (it emits forward only, into the half-space ahead of its plane).
        name : str, default "light"
            The light's name.
        source, field : str
            Where the light comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            A disk of radius 0 with one luxel.

        Raises
        ------
        SceneError
            For an invalid argument.
        """
        return cls.disk(center, aim, 0.0, luxels=1, name=name, source=source, field=field)

    @classmethod
    def rectangle(cls, center: "np.typing.ArrayLike", aim: "np.typing.ArrayLike", width: float, height: float,
                  luxels: int | tuple[int, int] = 16, pattern: str = "grid", seed: int = 0,
                  intensity: "np.typing.ArrayLike | None" = None, up: "np.typing.ArrayLike | None" = None,
                  name: str = "light", source: str = "<arrays>", field: str = "light") -> "AreaLight":
        """A ``width`` (along u) x ``height`` (along v) light on a ``gx x gy`` grid.

        Parameters
        ----------
        center : (3,) array_like of float
            The light's centre (world coordinates).
        aim : (3,) array_like of float
            The point it faces (sets the light vector ``w``).
        width, height : float
            Its sides along ``u`` and ``v`` (scene units, >= 0; a side of 0 needs one luxel across it).
        luxels : int or (int, int), default 16
            ``G`` (a ``G x G`` grid) or ``(gx, gy)``, each 1..64.
        pattern : {"grid", "jittered"}, default "grid"
            Sample at the cell centres, or at one seeded random point of each cell.
        seed : int, default 0
            Seed of the jittered pattern.
        intensity : (gy, gx) array_like of float, optional
            Relative luxel intensities, >= 0 (default uniform).
        up : (3,) array_like of float, optional
            Up direction of the light frame (see :func:`light_frame`).
        name : str, default "light"
            The light's name.
        source, field : str
            Where the light comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            The light.

        Raises
        ------
        SceneError
            For any invalid argument.
        """
        wd = positive(width, source, f"{field}.width", allow_zero=True)
        ht = positive(height, source, f"{field}.height", allow_zero=True)
        g = _grid_size(luxels, source, field)
        return cls._build(center, aim, up, "rectangle", (-wd / 2, wd / 2, -ht / 2, ht / 2), g,
                          lambda x, y: np.ones(np.shape(x), bool), pattern, seed, intensity, name, source, field)

    @classmethod
    def polygon(cls, center: "np.typing.ArrayLike", aim: "np.typing.ArrayLike", vertices: "np.typing.ArrayLike",
                luxels: int | tuple[int, int] = 16, pattern: str = "grid", seed: int = 0,
                intensity: "np.typing.ArrayLike | None" = None, up: "np.typing.ArrayLike | None" = None,
                name: str = "light", source: str = "<arrays>", field: str = "light") -> "AreaLight":
        """A simple polygon given by (K, 2) light-plane vertices around ``center`` (even-odd rule).

        Parameters
        ----------
        center : (3,) array_like of float
            The light's centre (world coordinates): the origin of the vertices' coordinates.
        aim : (3,) array_like of float
            The point it faces (sets the light vector ``w``).
        vertices : (K, 2) array_like of float
            ``(u, v)`` offsets from ``center`` (scene units), K >= 3, non-zero area.
        luxels : int or (int, int), default 16
            ``G`` or ``(gx, gy)`` over the polygon's bounding rectangle, each 1..64.
        pattern : {"grid", "jittered"}, default "grid"
            Sample at the cell centres, or at one seeded random point of each cell inside the polygon.
        seed : int, default 0
            Seed of the jittered pattern.
        intensity : (gy, gx) array_like of float, optional
            Relative luxel intensities, >= 0 (default uniform).
        up : (3,) array_like of float, optional
            Up direction of the light frame (see :func:`light_frame`).
        name : str, default "light"
            The light's name.
        source, field : str
            Where the light comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            The light, with ``outline`` set to the vertices.

        Raises
        ------
        SceneError
            For fewer than 3 vertices, a polygon of zero area, or any other invalid argument.
        """
        poly = real_array(vertices, source, f"{field}.vertices", (None, 2))
        if len(poly) < 3:
            raise SceneError(source, f"{field}.vertices", "a polygon needs at least 3 vertices")
        if abs(_polygon_area(poly)) <= 0:
            raise SceneError(source, f"{field}.vertices", "the polygon has zero area")
        g = _grid_size(luxels, source, field)
        ext = (poly[:, 0].min(), poly[:, 0].max(), poly[:, 1].min(), poly[:, 1].max())
        light = cls._build(center, aim, up, "polygon", ext, g, lambda x, y: _inside_polygon(poly, x, y),
                           pattern, seed, intensity, name, source, field)
        light.outline = poly
        return light

    @classmethod
    def from_mask(cls, center: "np.typing.ArrayLike", aim: "np.typing.ArrayLike", mask: "np.typing.ArrayLike",
                  width: float | None = None, height: float | None = None, radius: float | None = None,
                  pattern: str = "grid", seed: int = 0, intensity: "np.typing.ArrayLike | None" = None,
                  up: "np.typing.ArrayLike | None" = None, name: str = "light", source: str = "<arrays>",
                  field: str = "light") -> "AreaLight":
        """A light given as a (gy, gx) bitmap (row 0 at -v, column 0 at -u).

        Its size is either ``width`` (and optionally ``height``) of the whole
        array, or ``radius``: square cells sized so the lit cells have the area
        of a disk of that radius (``cell = radius / sqrt(n_luxels / pi)``).
        The light's ``radius`` attribute is always that equal-area radius.
        The paper's lights are of this kind: ``data/lights/paper_disk_16x16_100.txt``
        (100 luxels in 16 x 16: the lit disk spans about 0.7 of the array).

        Parameters
        ----------
        center : (3,) array_like of float
            The light's centre (world coordinates).
        aim : (3,) array_like of float
            The point it faces (sets the light vector ``w``).
        mask : (gy, gx) array_like of 0/1
            Which cells are luxels (:func:`load_mask` reads one from a file); each side 1..64, at least one set.
        width : float, optional
            Width of the whole array along ``u`` (scene units); give either this or ``radius``.
        height : float, optional
            Height along ``v`` (default: square cells).
        radius : float, optional
            The equal-area radius of the lit cells (square cells).
        pattern : {"grid", "jittered"}, default "grid"
            Sample at the cell centres, or at one seeded random point of each cell.
        seed : int, default 0
            Seed of the jittered pattern.
        intensity : (gy, gx) array_like of float, optional
            Relative luxel intensities, >= 0 (default uniform).
        up : (3,) array_like of float, optional
            Up direction of the light frame (see :func:`light_frame`).
        name : str, default "light"
            The light's name.
        source, field : str
            Where the light comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            The light (``shape="mask"``).

        Raises
        ------
        SceneError
            For a mask that is not a 2-D 0/1 array of 1..64 per side with a luxel set, both or neither of
            ``width`` and ``radius``, or any other invalid argument.
        """
        m = np.asarray(mask)
        if m.ndim != 2 or m.dtype.kind not in "biu" or not np.all((m == 0) | (m == 1)):
            raise SceneError(source, f"{field}.mask", "expected a 2-D array of 0/1 values")
        gy, gx = m.shape
        for n, axis in ((gx, "columns"), (gy, "rows")):
            if not 1 <= n <= config.MAX_LUXELS:
                raise SceneError(source, f"{field}.mask", f"{n} {axis}; allowed 1..{config.MAX_LUXELS}")
        if not m.any():
            raise SceneError(source, f"{field}.mask", "has no luxel set to 1")
        mb = m.astype(bool)
        if (width is None) == (radius is None):
            raise SceneError(source, f"{field}.radius", "give the mask light's size as either radius or width")
        if radius is not None:
            cell = positive(radius, source, f"{field}.radius") / np.sqrt(mb.sum() / np.pi)
            wd, ht = gx * cell, gy * cell
        else:
            wd = positive(width, source, f"{field}.width")
            ht = wd * gy / gx if height is None else positive(height, source, f"{field}.height")
        ext = (-wd / 2, wd / 2, -ht / 2, ht / 2)
        x0, dx, y0, dy = ext[0], wd / gx, ext[2], ht / gy

        def inside(x, y):  # the cell containing (x, y) is set
            i = np.clip(np.floor((np.asarray(x) - x0) / dx).astype(int), 0, gx - 1)
            j = np.clip(np.floor((np.asarray(y) - y0) / dy).astype(int), 0, gy - 1)
            return mb[j, i]

        light = cls._build(center, aim, up, "mask", ext, (gx, gy), inside, pattern, seed, intensity,
                           name, source, field, fixed_mask=mb)
        dx, dy = wd / gx, ht / gy
        light.radius = float(np.sqrt(mb.sum() * dx * dy / np.pi)) if np.isclose(dx, dy) else None
        return light

    @classmethod
    def _build(cls, center, aim, up, shape, ext, grid, inside, pattern, seed, intensity, name, source,
               field, radius=None, fixed_mask=None):
        if pattern not in PATTERNS:
            raise SceneError(source, f"{field}.pattern", f"must be one of {', '.join(PATTERNS)}; got {pattern!r}")
        seed = integer(seed, source, f"{field}.seed", 0, 2**63 - 1)
        u, v, w = light_frame(center, aim, up, source, field)
        gx, gy = grid
        x0, x1, y0, y1 = (float(e) for e in ext)
        size_field = f"{field}." + {"disk": "radius", "polygon": "vertices",
                                    "distant": "angular_diameter"}.get(shape, "width")
        span = max(x1 - x0, y1 - y0)
        if not max(abs(x0), abs(x1), abs(y0), abs(y1)) <= config.MAX_COORDINATE:
            raise SceneError(source, size_field, f"the light extends {span:.3g}; supported: up to "
                             f"{config.MAX_COORDINATE:g} (scale the scene's units)")
        if 0.0 < span < config.MIN_LENGTH:
            raise SceneError(source, size_field, f"the light spans {span:.3g}; supported: 0 (a point or line "
                             f"light) or at least {config.MIN_LENGTH:g}")
        if not float(np.abs(np.asarray(center, float)).max()) <= config.MAX_COORDINATE:
            raise SceneError(source, f"{field}.center", f"a coordinate beyond +-{config.MAX_COORDINATE:g} "
                             "(the supported range; scale the scene's units)")
        for n, size, axis in ((gx, x1 - x0, "u (its width)"), (gy, y1 - y0, "v (its height)")):
            # luxels that coincide would be scan-converted as if a cell apart: refuse rather than guess
            if n > 1 and not size > 0.0:
                if shape == "disk":
                    raise SceneError(source, f"{field}.luxels", f"a disk of radius 0 is a point light, so its "
                                     f"{n} x {n} luxels would coincide; give luxels = 1 (or a radius > 0)")
                raise SceneError(source, f"{field}.luxels", f"the light has no extent along {axis}, so its "
                                 f"{n} luxels across it would coincide; give one luxel across that axis "
                                 "(luxels = [gx, 1] for a line along u, [1, gy] along v, 1 for a point) "
                                 "or a size > 0")
        dx, dy = (x1 - x0) / gx, (y1 - y0) / gy
        ci = x0 + (np.arange(gx) + 0.5) * dx
        cj = y0 + (np.arange(gy) + 0.5) * dy
        X, Y = np.meshgrid(ci, cj, indexing="xy")  # (gy, gx)
        mask = fixed_mask if fixed_mask is not None else np.asarray(inside(X, Y), bool)
        if not mask.any():
            raise SceneError(source, f"{field}.luxels", "no cell centre lies inside the light's shape; "
                             "use more luxels or a larger light")
        samples = np.stack([X, Y], -1)
        if pattern == "jittered" and gx * gy > 1:
            rng = np.random.default_rng(seed)
            done = np.zeros(X.shape, bool)
            for _ in range(32):  # rejection: keep each jittered point inside the shape
                jx = X + (rng.random(X.shape) - 0.5) * dx
                jy = Y + (rng.random(Y.shape) - 0.5) * dy
                take = ~done & np.asarray(inside(jx, jy), bool)
                samples[take] = np.stack([jx, jy], -1)[take]
                done |= take
            # cells whose 32 draws all fell outside keep their centre (inside by construction)
        inten = None
        if intensity is not None:
            inten = real_array(intensity, source, f"{field}.intensity", (gy, gx))
            if np.any(inten < 0):
                raise SceneError(source, f"{field}.intensity", "luxel intensities must be >= 0")
            if not inten[mask].sum() > 0:
                raise SceneError(source, f"{field}.intensity", "the luxels' intensities sum to 0")
        return cls(center=np.asarray(center, float), u=u, v=v, w=w, shape=shape,
                   cell_origin=np.array([x0, y0]), cell_size=np.array([dx, dy]), mask=mask,
                   samples=samples, intensity=inten, pattern=pattern, seed=seed, name=name, radius=radius,
                   frame_given=(np.array(center, float), np.array(aim, float),
                                None if up is None else np.array(up, float)))

    def __repr__(self):
        x0, x1, y0, y1 = self.extent
        size = f"{x1 - x0:.4g} x {y1 - y0:.4g}"
        if self.radius is not None and self.shape in ("disk", "mask"):
            size = f"radius {self.radius:.4g}" if self.shape == "disk" else \
                f"{size} (equal-area radius {self.radius:.4g})"
        if self.is_point and not x1 > x0:
            size = "a point"
        gx, gy = self.grid
        kind = "weighted" if self.intensity is not None else "homogeneous"
        if self.is_distant:
            return (f"AreaLight {self.name!r}: distant, {self.angular_diameter:.4g} degrees across, toward "
                    f"{reprs.vec(self.direction)}; {self.n_luxels} luxel{'s' if self.n_luxels != 1 else ''} on "
                    f"{gx} x {gy} ({self.pattern}, {kind})")
        return (f"AreaLight {self.name!r}: {self.shape}, {size}, at {reprs.vec(self.center)} facing "
                f"{reprs.vec(self.w)}; {self.n_luxels} luxel{'s' if self.n_luxels != 1 else ''} on {gx} x {gy} "
                f"({self.pattern}, {kind})"
                + (f", attenuation {self.attenuation}" if self.attenuation != "none" else ""))

    # ----------------------------------------------------------------- queries
    @property
    def grid(self) -> tuple[int, int]:
        """``(gx, gy)``: columns and rows of the luxel grid."""
        return self.mask.shape[1], self.mask.shape[0]

    @property
    def is_distant(self) -> bool:
        """Whether the light is at infinity (:meth:`distant`): its luxels are directions."""
        return self.direction is not None

    @property
    def n_luxels(self) -> int:
        """Number of luxels (cells of the mask that are set)."""
        return int(self.mask.sum())

    @property
    def is_point(self) -> bool:
        """Whether the light has a single luxel (a point light, or any one-luxel light: hard shadows)."""
        return self.n_luxels == 1

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """``(x0, x1, y0, y1)``: the grid's bounding rectangle in light-plane coordinates."""
        (x0, y0), (dx, dy), (gx, gy) = self.cell_origin, self.cell_size, self.grid
        return x0, x0 + gx * dx, y0, y0 + gy * dy

    def luxel_offsets(self) -> np.ndarray:
        """(L, 2) light-plane ``(x, y)`` of each luxel's sample, in luxel order.

        Returns
        -------
        (L, 2) float64 ndarray
            Scene units along ``u`` and ``v`` from the centre.
        """
        return self.samples[self.mask]

    def luxel_positions(self) -> np.ndarray:
        """(L, 3) float64 world positions of the luxels' samples, in luxel order (see module doc).

        Returns
        -------
        (L, 3) float64 ndarray
            World coordinates.

        Raises
        ------
        SceneError
            For a distant light, whose luxels are directions (:meth:`luxel_directions`).
        """
        if self.is_distant:
            raise SceneError("<light>", f"{self.name}.luxels", "a distant light's luxels are directions, not "
                             "positions (luxel_directions)")
        xy = self.luxel_offsets()
        return self.center + xy[:, :1] * self.u + xy[:, 1:] * self.v

    def luxel_directions(self) -> np.ndarray:
        """(L, 3) float64 world directions toward a distant light's luxels, in luxel order.

        Luxel ``i`` of tangent coordinates ``τ`` is the direction ``direction + τ_x u + τ_y v`` (not
        normalised: its component along ``direction`` is 1).

        Returns
        -------
        (L, 3) float64 ndarray
            World directions.

        Raises
        ------
        SceneError
            For a finite light (its luxels are positions: :meth:`luxel_positions`).
        """
        if not self.is_distant:
            raise SceneError("<light>", f"{self.name}.luxels", "only a distant light's luxels are directions "
                             "(luxel_positions)")
        t = self.luxel_offsets()
        return self.direction + t[:, :1] * self.u + t[:, 1:] * self.v

    def weight_grid(self) -> np.ndarray | None:
        """(gy, gx) float64 luxel weights: intensity x window transmission; None when both are absent.

        The paper's light passes "through a window which can represent a
        transmission function over its surface": a transmission map weighs each
        luxel like a non-homogeneous intensity does, and costs nothing where
        neither is given (the luxels are simply counted).

        Returns
        -------
        (gy, gx) float64 ndarray or None
            The weights of every cell (luxel or not).
        """
        if self.intensity is None and self.transmission is None:
            return None
        w = np.ones(self.mask.shape) if self.intensity is None else np.array(self.intensity, float)
        if self.transmission is not None:
            w = w * self.transmission
        return w

    def luxel_weights(self) -> np.ndarray:
        """(L,) float64 weight of each luxel in luxel order (ones for a homogeneous, open light).

        Returns
        -------
        (L,) float64 ndarray
            The weights.
        """
        w = self.weight_grid()
        return np.ones(self.n_luxels) if w is None else w[self.mask]

    def with_transmission(self, transmission: "np.typing.ArrayLike", source: str = "<arrays>",
                          field: str = "light.transmission") -> "AreaLight":
        """The same light seen through a window: (gy, gx) transmission in [0, 1] per luxel.

        Parameters
        ----------
        transmission : (gy, gx) array_like of float
            Transmission of each cell, in [0, 1].
        source, field : str
            Where the map comes from (file and dotted field), for errors.

        Returns
        -------
        AreaLight
            A copy with ``transmission`` set.

        Raises
        ------
        SceneError
            For a map of the wrong shape, values outside [0, 1], or a window that lets no light through.
        """
        import dataclasses

        t = real_array(transmission, source, field, self.mask.shape)
        if np.any(t < 0) or np.any(t > 1):
            raise SceneError(source, field, "transmission values must be in [0, 1]")
        w = t if self.intensity is None else t * self.intensity
        if not w[self.mask].sum() > 0:
            raise SceneError(source, field, "the window lets no light through (transmission x intensity sums to 0)")
        return dataclasses.replace(self, transmission=t)

    def spot_cosines(self) -> tuple[float, float]:
        """``(cos outer, cos inner)`` half-angles of the spot cone (``spot_angle``, ``spot_angle - spot_softness``).

        Returns
        -------
        (float, float)
            The cosines of the outer and inner half-angles.
        """
        outer = np.radians(self.spot_angle)
        inner = np.radians(max(self.spot_angle - self.spot_softness, 0.0))
        return float(np.cos(outer)), float(np.cos(inner))

    def outline_world(self, n: int = 64) -> np.ndarray:
        """(K, 3) world points around the light's shape (for drawing it).

        Parameters
        ----------
        n : int, default 64
            Points around a disk (or a mask light with a radius); polygons and rectangles give their corners.

        Returns
        -------
        (K, 3) float64 ndarray
            World coordinates.
        """
        x0, x1, y0, y1 = self.extent
        if self.shape == "disk" or (self.shape == "mask" and self.radius):
            r = self.radius
            t = np.linspace(0, 2 * np.pi, n, endpoint=False)
            xy = np.stack([r * np.cos(t), r * np.sin(t)], 1)
        elif self.shape == "polygon":
            xy = self.outline
        else:
            xy = np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
        return self.center + xy[:, :1] * self.u + xy[:, 1:] * self.v


def load_mask(path: str | Path, source: str | None = None, field: str = "mask") -> np.ndarray:
    """Read a luxel mask text file: rows of 0/1 (``.`` / ``#`` also accepted), top row = +v.

    Parameters
    ----------
    path : str or os.PathLike
        The text file.
    source : str, optional
        The scene file that refers to it, for errors (default ``path``).
    field : str, default "mask"
        The dotted field that names it, for errors.

    Returns
    -------
    (gy, gx) bool ndarray
        Row 0 at -v (the grid's order), i.e. the file's last line first, so the file reads as the light
        seen from the scene.

    Raises
    ------
    SceneError
        When the file cannot be read, holds characters other than 0/1 (or ``.`` and ``#``), or its rows
        differ in length or are empty.
    """
    p = Path(path)
    src = source or str(p)
    try:
        text = p.read_text()
    except OSError as e:
        raise SceneError(src, field, f"cannot read mask file {str(p)!r}: {e.strerror}") from None
    rows = []
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip() if not set(line.strip()) <= {".", "#"} else line.strip()
        if not line:
            continue
        bits = line.replace(" ", "").replace(".", "0").replace("#", "1")
        if not set(bits) <= {"0", "1"}:
            raise SceneError(src, field, f"mask file {str(p)!r}: rows may contain only 0/1 (or . and #)")
        rows.append([int(b) for b in bits])
    if not rows or len({len(r) for r in rows}) != 1:
        raise SceneError(src, field, f"mask file {str(p)!r}: rows must all have the same, non-zero length")
    return np.array(rows[::-1], dtype=bool)


def _grid_size(luxels, source, field, square=False):
    if isinstance(luxels, (list, tuple, np.ndarray)):
        if square or len(luxels) != 2:
            allowed = "an integer G" if square else "an integer G or a pair [gx, gy]"
            raise SceneError(source, f"{field}.luxels", f"expected {allowed}, each from 1 to {config.MAX_LUXELS}")
        return tuple(integer(g, source, f"{field}.luxels", 1, config.MAX_LUXELS) for g in luxels)
    g = integer(luxels, source, f"{field}.luxels", 1, config.MAX_LUXELS)
    return g, g


def _polygon_area(p):
    x, y = p[:, 0], p[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def _inside_polygon(poly, x, y):
    """Even-odd point-in-polygon test, vectorised over ``x, y``."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    inside = np.zeros(x.shape, bool)
    n = len(poly)
    for k in range(n):
        (xa, ya), (xb, yb) = poly[k], poly[(k + 1) % n]
        cross = (ya > y) != (yb > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xint = xa + (y - ya) * (xb - xa) / (yb - ya)
        inside ^= cross & (x < xint)
    return inside
