"""``mesh.lightbuffer``: occlusion fields as a PyVista dataset accessor (PyVista >= 0.48).

Registered through the ``pyvista.accessors`` entry point (``pyproject.toml``),
so it is there as soon as ``lightbuffer_viz`` is installed, without importing
it first::

    field = mesh.lightbuffer.occlusion(scene)                # a new PolyData, exact at every vertex
    mesh.lightbuffer.occlusion(scene, inplace=True)          # the arrays added to ``mesh`` itself
    field = mesh.lightbuffer.occlusion(scene, casts=True)    # ``mesh`` also shadows itself and the scene
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import pyvista as pv

if TYPE_CHECKING:
    from collections.abc import Callable

    from numpy.typing import ArrayLike

    from .scene.scene import Scene


@pv.register_dataset_accessor("lightbuffer", pv.DataSet)
class LightBufferAccessor:
    """Soft-shadow filters on any PyVista dataset (its surface is used).

    Reached as ``dataset.lightbuffer``; PyVista makes one per dataset.

    Parameters
    ----------
    dataset : pyvista.DataSet
        The dataset the filters work on.
    """

    def __init__(self, dataset: pv.DataSet) -> None:
        self._dataset = dataset

    def occlusion(self, scene: Scene, *, refine: bool | None = None, inplace: bool = False, casts: bool = False,
                  max_edge: float | None = None, min_edge: float | ArrayLike | None = None,
                  tolerance: float | None = None, terminator: str = "smooth", lb_resolution: int | None = None,
                  offset: float | ArrayLike | None = None, adaptive: bool = False,
                  coarse_spacing: float | None = None, compare: bool = False,
                  progress: Callable[[int], object] | None = None) -> pv.PolyData:
        """Occlusion of every light of ``scene`` at this surface's vertices.

        Parameters
        ----------
        scene : lightbuffer_viz.Scene
            Supplies the lights and the shadow casters.
        refine : bool, optional
            Refinement that follows the shadow (default, unless ``inplace``):
            a new surface, this one subdivided to ``max_edge`` and then split
            conformingly along every edge whose ends differ in state, or in
            occlusion by more than ``tolerance``, down to ``min_edge``
            (:func:`lightbuffer_viz.fields.occlusion_field`, docs/design.md
            §13).  False: the occlusion at this surface's own vertices.
        inplace : bool, default False
            Add the point and field arrays to this dataset and return it, as
            PyVista filters do (with ``refine=False``, the default then).  It
            must be a triangulated surface (:class:`pyvista.PolyData` of
            triangles), whose points are then the field's; otherwise a new
            PolyData is the only answer and ``inplace=True`` is refused.
        casts : bool, default False
            Make this surface an occluder too, so it shadows itself and the
            scene's receivers: the same as building the scene with it
            included.  By default it only receives.
        max_edge : float, optional
            Subdivide uniformly first, to edges of at most this (scene units);
            with refinement default 1/100 of this surface's diagonal.
        min_edge : float or sequence of float, optional
            Per light, the shortest edge refinement splits (scene units);
            default an eighth of the light's typical penumbra width
            (:func:`lightbuffer_viz.fields.refinement_edges`).
        tolerance : float, optional
            Largest occlusion difference refinement leaves along an edge
            longer than ``min_edge`` (default ``config.FIELD_TOLERANCE``, 0.1).
        terminator : {"smooth", "none"}, default "smooth"
            Shadow-terminator treatment: "smooth" evaluates the smooth surface
            the vertex normals describe (Hanika's shift of the query points,
            and nothing seen behind the tangent plane); "none" the flat
            triangles themselves, with their faceted self-shadows near the
            terminator (:func:`lightbuffer_viz.refine.query_points`).
        lb_resolution : int, optional
            ``B`` of the paper's light buffer where one is used (no effect on
            the result; default ``config.DEFAULT_LB_RESOLUTION``).
        offset : float or (N,) array_like, optional
            Distance (scene units) the vertices are lifted along their
            normals before evaluation; default 1e-4 of this surface's own
            diagonal (:func:`lightbuffer_viz.scene.scene.receiver_offset`).
        adaptive : bool, default False
            Mesh-space adaptive evaluation: exact on a coarse subset and
            along every edge whose ends differ in state, interpolated
            elsewhere (:func:`lightbuffer_viz.fields.adaptive_vertex_occlusion`).
        coarse_spacing : float, optional
            With ``adaptive``: spacing of the coarse subset (scene units).
        compare : bool, default False
            With ``adaptive``: also compute the exact field and record the error.
        progress : callable, optional
            ``progress(k)`` after each chunk of ``k`` point evaluations.

        Returns
        -------
        pyvista.PolyData
            This dataset (``inplace=True``) or a new surface, with

            * point data ``occlusion_<k>`` (float64 in [0, 1]: the share of
              light ``k`` hidden) and ``state_<k>`` (int8: 0 lit, 1 penumbra,
              2 umbra) for each light, ``occlusion`` / ``state`` for light 0
              with one light (else the mean occlusion and its state),
              ``receiver_offset`` (float64, scene units), ``Normals``, and
              ``query_points`` ((N, 3) float64: where each vertex's occlusion
              was computed), and with ``adaptive`` ``exact_<k>`` (uint8: 1
              where computed exactly);
            * field data: the settings (``lb_resolution``, ``adaptive``,
              ``casts``, ``refine``, ``terminator``, ``tolerance``,
              ``max_edge``, ``min_edge_<k>``), the refinement's
              ``start_vertices``, ``refine_passes``, ``refine_stopped`` and
              ``refine_s``, per light its name, build and occlusion seconds
              and mean candidates, and with ``compare`` the errors.

        Raises
        ------
        SceneError
            For ``inplace=True`` with refinement, or on a dataset that is not a triangulated
            :class:`pyvista.PolyData`; and for the invalid settings
            :func:`lightbuffer_viz.fields.occlusion_field` refuses.
        """
        import dataclasses

        from . import config
        from .errors import SceneError
        from .fields import _mesh_arrays, occlusion_field
        from .scene.mesh import Mesh

        ds = self._dataset
        if refine is None:
            refine = not inplace
        if inplace and refine:
            raise SceneError("mesh.lightbuffer.occlusion", "inplace",
                             "refinement makes a new surface with more vertices, so it cannot be added in place; "
                             "use refine=False with inplace=True, or keep the returned field")
        if inplace and not (isinstance(ds, pv.PolyData) and ds.n_cells and ds.is_all_triangles):
            raise SceneError("mesh.lightbuffer.occlusion", "inplace",
                             f"needs a triangulated surface (pyvista.PolyData of triangles), got a "
                             f"{type(ds).__name__}"
                             f"{' that is not all triangles' if isinstance(ds, pv.PolyData) else ''};"
                             " use the returned field instead (inplace=False), or triangulate() first")
        if casts:
            pts, faces, normals = _mesh_arrays(ds)
            own = Mesh(pts, faces, normals, name="accessor surface")
            scene = dataclasses.replace(scene, meshes=list(scene.meshes) + [own])  # (validated as a new scene)
        field = occlusion_field(ds, scene, config.DEFAULT_LB_RESOLUTION if lb_resolution is None else lb_resolution,
                                offset, adaptive=adaptive, coarse_spacing=coarse_spacing, compare=compare,
                                progress=progress, refine=refine, max_edge=max_edge, min_edge=min_edge,
                                tolerance=config.FIELD_TOLERANCE if tolerance is None else tolerance,
                                terminator=terminator)
        field.field_data["casts"] = [bool(casts)]
        if not inplace:
            return field
        for name in field.point_data.keys():
            ds.point_data[name] = field.point_data[name]
        for name in field.field_data.keys():
            ds.field_data[name] = field.field_data[name]
        return ds
