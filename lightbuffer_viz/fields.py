"""Occlusion fields on the vertices of a scene's receiving meshes.

Receivers are the vertices of every mesh with ``receives_shadows``, offset
along their vertex normal by ``offset`` (default ``config.RECEIVER_OFFSET``
times the scene size, i.e. 1e-4 of the scene diagonal) so that a surface
does not shadow itself through rounding.  The side that is shaded is the
side the normals point to (outward for closed primitives, "up" for the
sheets of the shipped scenes).

The result is a :class:`pyvista.PolyData` (all receivers merged) with point
arrays ``occlusion_<k>`` (float64) and ``state_<k>`` (int8: 0 lit,
1 penumbra, 2 umbra) per light ``k``, plus ``occlusion`` / ``state`` when
the scene has one light; cell array ``mesh_id``; field data recording the
settings and timings.
"""

import time

import numpy as np

from . import config
from .api import ShadowSetup, occlusion_state
from .scene.mesh import levels_for_edge, subdivide


def receiver_meshes(scene, max_edge=None):
    """The scene's receiving meshes, subdivided so no edge is longer than ``max_edge`` (if given)."""
    out = []
    for k in scene.receivers():
        m = scene.meshes[k]
        if max_edge is not None and m.n_faces:
            m = subdivide(m, levels_for_edge(m, max_edge))
        out.append((k, m))
    return out


def scene_field(scene, lb_resolution=config.DEFAULT_LB_RESOLUTION, max_edge=None, offset=None,
                progress=None):
    """Occlusion of every light at every receiver vertex, as a PyVista PolyData.

    Parameters
    ----------
    scene : Scene
    lb_resolution : int
        ``B`` of each light buffer.
    max_edge : float, optional
        Subdivide receivers until no edge is longer (scene units); None keeps them.
    offset : float, optional
        Normal offset of the receiver points (scene units).
    progress : callable, optional
        ``progress(k)`` after each chunk of ``k`` point evaluations.

    Returns
    -------
    pyvista.PolyData
    """
    import pyvista as pv

    offset = config.RECEIVER_OFFSET * scene.size if offset is None else float(offset)
    parts = receiver_meshes(scene, max_edge)
    verts, faces, normals, mesh_id, base = [], [], [], [], 0
    for k, m in parts:
        verts.append(m.vertices)
        normals.append(m.vertex_normals())
        faces.append(m.faces + base)
        mesh_id.append(np.full(m.n_faces, k, np.int32))
        base += m.n_vertices
    v, f, n = np.vstack(verts), np.vstack(faces), np.vstack(normals)
    pd = pv.PolyData(v, np.hstack([np.full((len(f), 1), 3), f]).ravel())
    pd.cell_data["mesh_id"] = np.concatenate(mesh_id)
    pd.point_data["Normals"] = n
    points = v + offset * n
    timings = {}
    for li, light in enumerate(scene.lights):
        t0 = time.perf_counter()
        setup = ShadowSetup(scene, li, lb_resolution)
        t1 = time.perf_counter()
        rows, stats = setup.rows(points, progress)
        occ = setup.occlusion_from_rows(rows)
        t2 = time.perf_counter()
        pd.point_data[f"occlusion_{li}"] = occ
        pd.point_data[f"state_{li}"] = occlusion_state(occ)
        timings[f"light_{li}_build_s"] = t1 - t0
        timings[f"light_{li}_occlusion_s"] = t2 - t1
        timings[f"light_{li}_mean_candidates"] = float(stats[:, 1].mean()) if len(stats) else 0.0
        pd.field_data[f"light_{li}_name"] = [light.name]
        pd.field_data[f"light_{li}_luxels"] = [light.n_luxels]
    if len(scene.lights) == 1:
        pd.point_data["occlusion"] = pd.point_data["occlusion_0"]
        pd.point_data["state"] = pd.point_data["state_0"]
    pd.field_data["scene"] = [scene.name]
    pd.field_data["lb_resolution"] = [int(lb_resolution)]
    pd.field_data["receiver_offset"] = [offset]
    pd.field_data["max_edge"] = [np.nan if max_edge is None else float(max_edge)]
    for key, val in timings.items():
        pd.field_data[key] = [val]
    return pd, timings
