"""``mesh.lightbuffer``: occlusion fields as a PyVista dataset accessor (PyVista >= 0.48).

Registered through the ``pyvista.accessors`` entry point (``pyproject.toml``),
so it is there as soon as ``lightbuffer_viz`` is installed, without importing
it first::

    field = mesh.lightbuffer.occlusion(scene)              # exact at every vertex
    field = mesh.lightbuffer.occlusion(scene, adaptive=True)
"""

import pyvista as pv


@pv.register_dataset_accessor("lightbuffer", pv.DataSet)
class LightBufferAccessor:
    """Soft-shadow filters on any PyVista dataset (its surface is used)."""

    def __init__(self, dataset):
        self._dataset = dataset

    def occlusion(self, scene, **kwargs):
        """:func:`lightbuffer_viz.fields.occlusion_field` of this dataset under ``scene``'s lights."""
        from .fields import occlusion_field

        return occlusion_field(self._dataset, scene, **kwargs)
