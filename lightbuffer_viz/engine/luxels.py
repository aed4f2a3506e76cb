"""The engine's view of a light's luxels: plain arrays the kernels read.

Built from a scene light by :func:`make_luxels`; kernels never see the
scene model.
"""

from typing import NamedTuple

import numpy as np

from .bits import rows_from_mask


class Luxels(NamedTuple):
    """Luxel arrays in light-plane coordinates (scene units, along u and v).

    Attributes
    ----------
    rows : (gy,) uint64
        Bit ``i`` of ``rows[j]`` set iff cell ``(i, j)`` is a luxel.
    samples : (gy, gx, 2) float64
        ``(x, y)`` sample of every cell.
    weights : (gy, gx) float64
        Relative intensity of every cell (0 where not a luxel).
    lattice : (4,) float64
        ``(x0, y0, dx, dy)``: cell centres are ``x0 + (i + 0.5) dx`` (grid
        pattern; ``dx, dy > 0`` always, a degenerate axis uses 1).
    clip : (4,) float64
        ``(cx0, cx1, cy0, cy1)``: a rectangle strictly containing every
        sample, never of zero width; the side planes of the homogeneous clip.
    half : (2,) float64
        ``(hx, hy)``: largest ``|x|``, ``|y|`` on the clip rectangle; the
        neighbourhood bound's light half-extents.
    grid : bool
        True when every sample is its cell centre (bit-row scan conversion);
        False (jittered) tests each sample against the polygon.
    weighted : bool
        True for a non-homogeneous light (weighted sums instead of popcount).
    distant : bool
        True for a distant light (docs/design.md §14): ``samples``, ``lattice``, ``clip`` and ``half`` are
        then tangent coordinates ``τ`` (dimensionless), and the cluster walk sees, from each point
        ``(a_p, b_p, d_p)``, the finite light whose luxels lie on the plane ``d = 0`` at
        ``(a_p, b_p) + d_p τ`` (:func:`lightbuffer_viz.engine.hierarchy_occlusion.distant_luxels`).
    """

    rows: np.ndarray
    samples: np.ndarray
    weights: np.ndarray
    lattice: np.ndarray
    clip: np.ndarray
    half: np.ndarray
    grid: bool
    weighted: bool
    distant: bool = False

    @property
    def n_luxels(self):
        return int(sum(bin(int(r)).count("1") for r in self.rows))


def make_luxels(mask, samples, cell_origin, cell_size, intensity, grid, scale, slack, distant=False):
    """Build :class:`Luxels`.

    Parameters
    ----------
    mask : (gy, gx) bool
    samples : (gy, gx, 2) float64
    cell_origin, cell_size : (2,) float64
    intensity : (gy, gx) float64 or None
    grid : bool
    scale : float
        Scene size; pads the clip rectangle of tiny (point) lights.
    slack : float
        Relative padding of the clip rectangle.
    distant : bool, default False
        A distant light: the coordinates are tangent coordinates (pass ``scale=1``).
    """
    mask = np.asarray(mask, bool)
    gy, gx = mask.shape
    x0, y0 = (float(c) for c in cell_origin)
    dx, dy = (float(c) for c in cell_size)
    if dx <= 0:
        x0, dx = x0 - 0.5, 1.0  # one column, centre unchanged
    if dy <= 0:
        y0, dy = y0 - 0.5, 1.0
    s = np.asarray(samples, np.float64)
    lo, hi = s[mask].min(axis=0), s[mask].max(axis=0)
    cell_lo = np.minimum(lo, np.array(cell_origin, float))
    cell_hi = np.maximum(hi, np.array(cell_origin, float) + np.array(cell_size, float) * [gx, gy])
    pad = slack * np.maximum(cell_hi - cell_lo, 0) + 1e-7 * scale
    clip = np.array([cell_lo[0] - pad[0], cell_hi[0] + pad[0], cell_lo[1] - pad[1], cell_hi[1] + pad[1]])
    half = np.array([max(abs(clip[0]), abs(clip[1])), max(abs(clip[2]), abs(clip[3]))])
    weights = np.zeros((gy, gx))
    weights[mask] = 1.0 if intensity is None else np.asarray(intensity, float)[mask]
    return Luxels(rows=rows_from_mask(mask), samples=np.ascontiguousarray(s), weights=weights,
                  lattice=np.array([x0, y0, dx, dy]), clip=clip, half=half,
                  grid=bool(grid), weighted=intensity is not None, distant=bool(distant))
