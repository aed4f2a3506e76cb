"""What a render computes: :class:`RenderSettings` (shared by :mod:`.render` and :mod:`.plan`, which both
read them; ``lightbuffer_viz.render.RenderSettings`` is the same class)."""

from __future__ import annotations

from dataclasses import dataclass

from . import config
from .errors import SceneError
from .scene.validate import integer


@dataclass
class RenderSettings:
    """What a render computes.

    Parameters
    ----------
    sampling : int, default 8
        ``S``: strip height and sample spacing of the adaptive interpolation; 1 = exact everywhere
        (1..1024).
    lb_resolution : int, default ``config.DEFAULT_LB_RESOLUTION``
        ``B`` of every light buffer (``engine="lightbuffer"``; speed only).
    luxels : int or None, default None
        Replace every light's grid by ``G x G`` luxels (mask lights become disks of their radius).
    supersample : int, default 1
        ``K``: render ``K x K`` samples per pixel and average them in linear light (1..8).
    engine : {"clusters", "lightbuffer"}, default "clusters"
        The exact engine behind every exact evaluation: the cluster hierarchy
        (default) or the paper's light buffer (for comparing them; the image
        is the same up to ties).
    terminator : {"smooth", "none"}, default "smooth"
        Shadow-terminator treatment of the shaded points on curved triangles (vertex normals off the face
        normal): ``"smooth"`` moves each toward the smooth surface by Hanika's shift
        (:func:`lightbuffer_viz.refine.hanika_shift`, docs/design.md §13), which removes most of the dark
        pixels flat triangles leave along terminators (not those along silhouettes, §13); ``"none"`` shades
        the flat triangles.
    """

    sampling: int = 8
    lb_resolution: int = config.DEFAULT_LB_RESOLUTION
    luxels: int | None = None
    supersample: int = 1
    engine: str = "clusters"
    terminator: str = "smooth"

    def validated(self, source: str = "<arrays>") -> RenderSettings:
        """These settings, checked: every value in range.

        Parameters
        ----------
        source : str, default "<arrays>"
            The scene file the settings are for, named in errors.

        Returns
        -------
        RenderSettings
            ``self``, unchanged.

        Raises
        ------
        SceneError
            For an unknown ``engine`` or ``terminator``, or a number out of its range.
        """
        from .api import ENGINES
        from .refine import TERMINATORS

        if self.engine not in ENGINES:
            raise SceneError(source, "engine", f"must be one of {', '.join(map(repr, ENGINES))}; got {self.engine!r}")
        if self.terminator not in TERMINATORS:
            raise SceneError(source, "terminator", f"must be one of {', '.join(map(repr, TERMINATORS))}; "
                             f"got {self.terminator!r}")
        integer(self.sampling, source, "sampling", 1, 1024)
        integer(self.lb_resolution, source, "lb_resolution", 1, config.MAX_LB_RESOLUTION)
        integer(self.supersample, source, "supersample", 1, 8)
        if self.luxels is not None:
            integer(self.luxels, source, "luxels", 1, config.MAX_LUXELS)
        return self

