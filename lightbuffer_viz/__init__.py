"""lightbuffer_viz: soft shadows from area lights (Fossum & Fussell, 1987).

Where things live:

* :mod:`lightbuffer_viz.scene`  — meshes, lights (luxels), materials, camera, scene files
* :mod:`lightbuffer_viz.engine` — Numba kernels: light space, light buffer, projection,
  scan conversion, exact occlusion, brute-force reference (no PyVista, no files)
* :mod:`lightbuffer_viz.api`    — ``occlusion`` / ``visible_luxels``: scene + points -> results
* :mod:`lightbuffer_viz.fields` — occlusion fields on mesh vertices (PyVista PolyData)
* :mod:`lightbuffer_viz.cluster` — Dask: lazy arrays of points, runs on a cluster (``--scheduler``)
* :mod:`lightbuffer_viz.viz`    — PyVista views and image export
* :mod:`lightbuffer_viz.bench`  — benchmarks (``lbviz bench``)
* :mod:`lightbuffer_viz.examples` — the shipped scenes by name (``data/`` inside the package)
* :mod:`lightbuffer_viz.cli`    — the ``lbviz`` command
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from .api import ShadowSetup, occlusion, occlusion_state, visible_luxels
from .errors import ClusterError, EngineError, LbvizError, SceneError, ViewError
from .scene import AreaLight, Camera, Material, Mesh, Scene

if TYPE_CHECKING:
    import os

__all__ = ["AreaLight", "Camera", "ClusterError", "EngineError", "LbvizError", "Material", "Mesh", "Scene", "SceneError",
           "ViewError", "ShadowSetup", "load_scene", "occlusion", "occlusion_state", "visible_luxels"]


def load_scene(path: str | os.PathLike) -> Scene:
    """Load a TOML scene file, or a shipped scene by name.

    A thin front of :func:`lightbuffer_viz.scene.loader.load_scene`: ``load_scene("paper_like")``
    loads a shipped scene (the names are :func:`lightbuffer_viz.examples.scene_names`).

    Parameters
    ----------
    path : str or os.PathLike
        A ``.toml`` scene file, or the name of a shipped scene.

    Returns
    -------
    Scene
        The validated scene, with ``source`` set to ``str(path)``.

    Raises
    ------
    SceneError
        For any problem with the file (missing, not TOML, an unknown key, a value of the wrong type or
        range) or with the scene it describes; the message names the file and the field.

    See Also
    --------
    lightbuffer_viz.scene.loader.load_scene : The loader itself.
    """
    from .scene.loader import load_scene as _load

    return _load(path)
