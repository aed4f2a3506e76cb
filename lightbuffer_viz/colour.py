"""Colour: light colours, sRGB encoding, image differences (all through colour-science).

Images are computed in linear sRGB (Rec. 709 primaries, D65 white) and
encoded to sRGB once, at output (docs/design.md §8).  The colour
mathematics is colour-science's (``import colour``); this module is glue:

* :func:`light_rgb` — a light's linear RGB from a colour temperature (a
  Planckian radiator: ``colour.sd_blackbody`` integrated with the CIE 1931 2°
  colour-matching functions by ``colour.sd_to_XYZ``) or a named CIE
  illuminant (``colour.CCS_ILLUMINANTS``), through ``colour.XYZ_to_RGB``.
* :func:`encode_srgb` / :func:`decode_srgb` — the sRGB transfer function
  (``colour.cctf_encoding`` / ``colour.cctf_decoding``, ``function="sRGB"``).
* :func:`ciede2000` — ΔE00 between two sRGB images (sRGB -> XYZ -> CIE Lab
  under D65, then ``colour.delta_E(method="CIE 2000")``).
* :func:`box_downsample` — averaging of k x k pixel blocks in linear light
  (supersampling).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import colour
import numpy as np

from .errors import LbvizError, SceneError

if TYPE_CHECKING:
    from collections.abc import Mapping

    from numpy.typing import ArrayLike

#: the observer of every chromaticity here
OBSERVER = "CIE 1931 2 Degree Standard Observer"

#: the RGB colourspace of images (linear values; encoded only at output)
COLOURSPACE = "sRGB"

#: CIE's names of the fluorescent illuminants F1..F12 -> colour-science's FL1..FL12
ILLUMINANT_ALIASES = {f"F{n}": f"FL{n}" for n in range(1, 13)}

#: illuminant names a light may give (colour-science's CIE 1931 2° table, plus F1..F12)
ILLUMINANTS = tuple(sorted(set(colour.CCS_ILLUMINANTS[OBSERVER]) | set(ILLUMINANT_ALIASES)))


def illuminant_xy(name: str, source: str = "<arrays>", field: str = "light.illuminant") -> np.ndarray:
    """CIE 1931 xy chromaticity of the illuminant ``name`` (one of :data:`ILLUMINANTS`).

    Parameters
    ----------
    name : str
        A CIE illuminant's name (``"A"``, ``"D65"``, ``"F2"``, ...; F1..F12 are colour-science's FL1..FL12).
    source, field : str
        Where the name comes from (the scene file and its field), for errors.

    Returns
    -------
    (2,) float64 ndarray
        The chromaticity ``(x, y)``.

    Raises
    ------
    SceneError
        Naming ``field`` and the allowed names when ``name`` is unknown.
    """
    if not isinstance(name, str) or name not in ILLUMINANTS:
        raise SceneError(source, field, f"unknown illuminant {name!r}; allowed: {', '.join(ILLUMINANTS)}")
    return np.asarray(colour.CCS_ILLUMINANTS[OBSERVER][ILLUMINANT_ALIASES.get(name, name)], float)


def temperature_xy(kelvin: float) -> np.ndarray:
    """CIE 1931 xy chromaticity of a Planckian (black-body) radiator at ``kelvin`` K.

    colour-science's ``sd_blackbody`` on the CIE 1931 2° colour-matching
    functions' wavelengths (360-830 nm, 1 nm), integrated by ``sd_to_XYZ``
    (``method="Integration"``; an emitter: equal-energy illuminant).  2856 K is CIE
    illuminant A; note that 6504 K is *not* D65 (D65 lies about 0.003 in
    ``Δuv`` above the Planckian locus: a black body of that temperature is a
    little more magenta); use ``illuminant = "D65"`` for daylight.

    Parameters
    ----------
    kelvin : float
        The temperature (K).

    Returns
    -------
    (2,) float64 ndarray
        The chromaticity ``(x, y)``.
    """
    cmfs = colour.MSDS_CMFS[OBSERVER]
    # an emitter: weighted by the equal-energy illuminant, on the CMFs' own wavelengths (no re-alignment)
    xyz = colour.sd_to_XYZ(colour.sd_blackbody(float(kelvin), cmfs.shape), cmfs, colour.sd_ones(cmfs.shape),
                           method="Integration")
    return np.asarray(colour.XYZ_to_xy(xyz), float)


def light_rgb(color: Mapping[str, object], source: str = "<arrays>", field: str = "light") -> np.ndarray:
    """Linear sRGB of a light from its ``AreaLight.color`` dictionary.

    Parameters
    ----------
    color : dict
        Keys as written by the scene loader: ``"temperature"`` (K) or
        ``"illuminant"`` (a name in :data:`ILLUMINANTS`), and ``"power"``
        (default 1).  Neither colour key: white.
    source, field : str
        Where the light comes from, for errors.

    Returns
    -------
    (3,) float64
        The chromaticity as XYZ with ``Y = 1`` (``colour.xy_to_XYZ``), to
        linear sRGB (``colour.XYZ_to_RGB``, no encoding), negative channels
        (out of the sRGB gamut: very low temperatures) clipped to 0, scaled so
        the largest channel is 1, times the power.

    Examples
    --------
    >>> light_rgb({"illuminant": "D65", "power": 2.0}).round(2).tolist()
    [2.0, 2.0, 2.0]
    """
    power = float(color.get("power", 1.0))
    if "illuminant" in color:
        xy = illuminant_xy(color["illuminant"], source, f"{field}.illuminant")
    elif "temperature" in color:
        xy = temperature_xy(color["temperature"])
    else:
        return np.full(3, power)
    rgb = np.asarray(colour.XYZ_to_RGB(colour.xy_to_XYZ(xy), COLOURSPACE), float)
    rgb = np.maximum(rgb, 0.0)
    return rgb / rgb.max() * power


def encode_srgb(linear: ArrayLike) -> np.ndarray:
    """(H, W, 3) uint8 sRGB image from linear RGB: clip to [0, 1], sRGB CCTF, round to 0..255.

    The transfer function is colour-science's ``cctf_encoding(function="sRGB")``
    (IEC 61966-2-1: ``12.92 x`` up to 0.0031308, ``1.055 x^(1/2.4) - 0.055`` above).

    Parameters
    ----------
    linear : (H, W, 3) array_like of float
        Linear RGB (any shape works; values outside [0, 1] are clipped).

    Returns
    -------
    (H, W, 3) uint8 ndarray
        The sRGB image, same shape as ``linear``.
    """
    x = np.clip(np.asarray(linear, float), 0.0, 1.0)
    v = np.asarray(colour.cctf_encoding(x, function="sRGB"), float)
    return np.rint(v * 255.0).astype(np.uint8)


def decode_srgb(img: ArrayLike) -> np.ndarray:
    """Linear float64 RGB from an 8-bit sRGB image (colour-science's ``cctf_decoding``, ``function="sRGB"``).

    Parameters
    ----------
    img : (H, W, 3) array_like of uint8
        The sRGB image (values 0..255).

    Returns
    -------
    (H, W, 3) float64 ndarray
        Linear RGB in [0, 1], same shape as ``img``.
    """
    v = np.asarray(img, float) / 255.0
    return np.asarray(colour.cctf_decoding(v, function="sRGB"), float)


def srgb_to_lab(img: ArrayLike) -> np.ndarray:
    """CIE Lab (D65 white, L in 0..100) of an 8-bit sRGB image, through colour-science.

    sRGB -> linear (``apply_cctf_decoding``) -> XYZ (``colour.RGB_to_XYZ``, the
    sRGB colourspace's D65 white, no adaptation) -> Lab (``colour.XYZ_to_Lab``).

    Parameters
    ----------
    img : (..., 3) array_like of uint8
        The sRGB image (values 0..255).

    Returns
    -------
    (..., 3) float64 ndarray
        ``L, a, b`` of each pixel.
    """
    rgb = np.asarray(img, float) / 255.0
    xyz = colour.RGB_to_XYZ(rgb, COLOURSPACE, apply_cctf_decoding=True)
    white = colour.RGB_COLOURSPACES[COLOURSPACE].whitepoint
    return np.asarray(colour.XYZ_to_Lab(xyz, white), float)


def ciede2000(img_a: ArrayLike, img_b: ArrayLike) -> np.ndarray:
    """(H, W) float64 CIEDE2000 colour difference ΔE00 between two 8-bit sRGB images.

    Each image goes through :func:`srgb_to_lab`; the difference is
    ``colour.delta_E(lab_a, lab_b, method="CIE 2000")`` (Sharma, Wu & Dalal 2005).

    Parameters
    ----------
    img_a, img_b : (H, W, 3) array_like of uint8
        The two sRGB images, of the same shape.

    Returns
    -------
    (H, W) float64 ndarray
        ΔE00 per pixel.

    Raises
    ------
    LbvizError
        When the images differ in shape or are not ``(..., 3)``.
    """
    a, b = np.asarray(img_a), np.asarray(img_b)
    if a.shape != b.shape or a.ndim < 1 or a.shape[-1] != 3:
        raise LbvizError(f"ciede2000 needs two (..., 3) images of the same shape; got {a.shape} and {b.shape}")
    return np.asarray(colour.delta_E(srgb_to_lab(a), srgb_to_lab(b), method="CIE 2000"), float)


def box_downsample(linear: ArrayLike, k: int) -> np.ndarray:
    """Average ``k x k`` blocks of a linear-light image: (H, W, ...) -> (H/k, W/k, ...).

    Averaging in linear light is what supersampling means (averaging encoded
    sRGB values would darken edges).

    Parameters
    ----------
    linear : (H, W, ...) array_like of float
        A linear-light image.
    k : int
        The block size; ``H`` and ``W`` must be multiples of ``k``.

    Returns
    -------
    (H/k, W/k, ...) float64 ndarray
        The block means.

    Raises
    ------
    LbvizError
        When ``k`` is not a positive integer or does not divide ``H`` and ``W``.
    """
    img = np.asarray(linear, float)
    if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1:
        raise LbvizError(f"box_downsample: k must be a positive integer, got {k!r}")
    h, w = img.shape[:2]
    if h % k or w % k:
        raise LbvizError(f"box_downsample: image size {w} x {h} is not a multiple of k = {k}")
    return img.reshape(h // k, k, w // k, k, *img.shape[2:]).mean(axis=(1, 3))
