"""The scene model: what is lit.  Plain data, validated at the edge (see :mod:`.loader`)."""

from .light import AreaLight, load_mask
from .loader import load_scene
from .mesh import Mesh
from .scene import Camera, Material, Scene

__all__ = ["AreaLight", "Camera", "Material", "Mesh", "Scene", "load_mask", "load_scene"]
