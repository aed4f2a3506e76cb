"""Shading (Phong x attenuation x (1 - occlusion)) and colour, against values worked out by hand."""

import numpy as np
import pytest

import colour
from lightbuffer_viz import colour as lbc
from lightbuffer_viz.engine.shading import ATT_INVERSE_SQUARE, ATT_NONE, ATT_SPOT, attenuation, shade
from lightbuffer_viz.errors import LbvizError, SceneError

KD = np.array([0.8, 0.5, 0.2])
KS = np.array([0.3, 0.4, 0.5])
AMBIENT = np.array([0.05, 0.1, 0.02])
BACKGROUND = np.array([0.2, 0.3, 0.4])
RGB = np.array([1.0, 2.0, 0.5])
S60, C60 = np.sin(np.radians(60)), 0.5


def unit(v):
    v = np.asarray(v, float)
    return v / np.linalg.norm(v)


def one_pixel(p, n, eye, lights, kd=KD, ks=KS, shininess=20.0, material=0):
    """Shade a 1 x 1 image; ``lights``: list of (centre, w, rgb, kind, params, occlusion)."""
    k = len(lights)
    out = np.full((1, 1, 3), np.nan)
    centre = np.array([lt[0] for lt in lights], float).reshape(k, 3)
    w = np.array([lt[1] for lt in lights], float).reshape(k, 3)
    rgb = np.array([lt[2] for lt in lights], float).reshape(k, 3)
    kind = np.array([lt[3] for lt in lights], np.int64)
    params = np.array([lt[4] for lt in lights], float).reshape(k, 3)
    occ = np.array([lt[5] for lt in lights], float).reshape(k, 1, 1)
    shade(np.asarray(p, float).reshape(1, 1, 3), np.asarray(n, float).reshape(1, 1, 3),
          np.full((1, 1), material, np.int32), np.asarray(eye, float), np.asarray(kd, float).reshape(1, 3),
          np.asarray(ks, float).reshape(1, 3), np.array([shininess]), centre, w, rgb, kind, params, occ,
          AMBIENT, BACKGROUND, out)
    return out[0, 0]


def lamp(centre, target=(0, 0, 0), rgb=RGB, kind=ATT_NONE, params=(0, 0, 0), occ=0.0):
    """A light at ``centre`` aimed at ``target``."""
    return (centre, unit(np.subtract(target, centre)), rgb, kind, params, occ)


# L at 60 degrees from N = +z (N . L = cos 60 = 1/2), 10 away; its mirror direction R = (-sin60, 0, cos60)
L60 = np.array([S60, 0.0, C60])
R60 = np.array([-S60, 0.0, C60])
EYE_OFF = 4.0 * unit([0.0, -1.0, 1.0])  # V . R60 = cos60 / sqrt(2): far from the highlight


# ------------------------------------------------------------------- Phong
@pytest.mark.parametrize("occ", [0.0, 0.5, 1.0])
def test_diffuse_at_60_degrees_scaled_by_one_minus_occlusion(occ):
    got = one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [lamp(10 * L60, occ=occ)], ks=(0, 0, 0))
    np.testing.assert_allclose(got, AMBIENT * KD + RGB * (1 - occ) * KD * 0.5, rtol=1e-12)


@pytest.mark.parametrize("occ", [0.0, 0.5, 1.0])
def test_specular_off_peak(occ):
    # V = unit(0, -1, 1): R . V = cos60 / sqrt(2); specular = ks (R . V)^20
    rv = C60 / np.sqrt(2)
    got = one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [lamp(10 * L60, occ=occ)])
    np.testing.assert_allclose(got, AMBIENT * KD + RGB * (1 - occ) * (KD * 0.5 + KS * rv ** 20), rtol=1e-12)


def test_specular_peak_when_r_equals_v():
    peak = one_pixel((0, 0, 0), (0, 0, 1), 3 * R60, [lamp(10 * L60)])
    np.testing.assert_allclose(peak, AMBIENT * KD + RGB * (KD * 0.5 + KS), rtol=1e-12)
    # 10 degrees off the mirror direction: R . V = cos 10
    a = np.radians(70)  # R is 60 degrees from +z towards -x; V is 70
    off = one_pixel((0, 0, 0), (0, 0, 1), 3 * np.array([-np.sin(a), 0, np.cos(a)]), [lamp(10 * L60)])
    np.testing.assert_allclose(off, AMBIENT * KD + RGB * (KD * 0.5 + KS * np.cos(np.radians(10)) ** 20),
                               rtol=1e-12)
    assert np.all(off < peak)


def test_ambient_only_behind_the_light_plane_or_grazing_away():
    ambient = AMBIENT * KD
    # the light is above, but aims away from the point (the point is behind its plane)
    behind = lamp(10 * L60, target=20 * L60)
    np.testing.assert_allclose(one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [behind]), ambient, rtol=1e-15)
    # the point exactly on the light's plane: (p - c) . w = 0
    on_plane = ((0, 0, 5), (1.0, 0.0, 0.0), RGB, ATT_NONE, (0, 0, 0), 0.0)
    np.testing.assert_allclose(one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [on_plane]), ambient, rtol=1e-15)
    # the light below the surface, the eye above it: N . L < 0
    below = lamp(-10 * R60)
    np.testing.assert_allclose(one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [below]), ambient, rtol=1e-15)
    # the light exactly in the tangent plane: N . L = 0
    grazing = lamp((10, 0, 0))
    np.testing.assert_allclose(one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [grazing]), ambient, rtol=1e-15)


def test_back_side_shaded_like_the_front_from_the_eye_side():
    lights = [lamp(10 * L60, occ=0.25)]
    front = one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, lights)
    back = one_pixel((0, 0, 0), (0, 0, -1), EYE_OFF, lights)
    np.testing.assert_array_equal(front, back)
    assert front[0] > AMBIENT[0] * KD[0]


def test_lights_add():
    a, b = lamp(10 * L60, occ=0.3), lamp(7 * unit([0, 0.6, 0.8]), rgb=(0.2, 0.1, 0.9), occ=0.8)
    both = one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [a, b])
    sep = one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [a]) + one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [b])
    np.testing.assert_allclose(both, sep - AMBIENT * KD, rtol=1e-12)


def test_background_pixels_and_no_lights():
    assert one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, [lamp(10 * L60)], material=-1).tolist() == BACKGROUND.tolist()
    np.testing.assert_allclose(one_pixel((0, 0, 0), (0, 0, 1), EYE_OFF, []), AMBIENT * KD, rtol=1e-15)


def test_image_pixels_are_independent():
    """A whole image (several materials, background, two lights) equals its pixels shaded one at a time."""
    rng = np.random.default_rng(7)
    h, w, m, k = 5, 7, 3, 2
    pos = np.concatenate([rng.uniform(-1, 1, (h, w, 2)), np.zeros((h, w, 1))], -1)
    nrm = rng.normal(size=(h, w, 3))
    nrm /= np.linalg.norm(nrm, axis=-1, keepdims=True)
    mat = rng.integers(-1, m, (h, w)).astype(np.int32)
    kd, ks, sh = rng.random((m, 3)), rng.random((m, 3)), rng.uniform(1, 50, m)
    eye = np.array([0.5, -4.0, 3.0])
    centre = np.array([[-3.0, 2.0, 6.0], [4.0, 1.0, 5.0]])
    lw = -centre / np.linalg.norm(centre, axis=1, keepdims=True)
    rgb = rng.random((k, 3))
    kind = np.array([ATT_INVERSE_SQUARE, ATT_SPOT], np.int64)
    params = np.array([[6.0, 0, 0], [np.cos(np.radians(12)), np.cos(np.radians(8)), 0]])
    occ = rng.random((k, h, w))
    out = np.empty((h, w, 3))
    shade(pos, nrm, mat, eye, kd, ks, sh, centre, lw, rgb, kind, params, occ, AMBIENT, BACKGROUND, out)
    for i in range(h):
        for j in range(w):
            one = np.empty((1, 1, 3))
            shade(pos[i:i + 1, j:j + 1], nrm[i:i + 1, j:j + 1], mat[i:i + 1, j:j + 1], eye, kd, ks, sh, centre,
                  lw, rgb, kind, params, occ[:, i:i + 1, j:j + 1], AMBIENT, BACKGROUND, one)
            np.testing.assert_array_equal(out[i, j], one[0, 0])
    assert np.all(out[mat < 0] == BACKGROUND)


# ------------------------------------------------------------- attenuation
def test_inverse_square_is_one_at_the_reference_distance_and_a_quarter_at_twice():
    c, w, params = np.array([0.0, 0.0, 4.0]), np.array([0.0, 0.0, -1.0]), np.array([4.0, 0.0, 0.0])
    assert attenuation(ATT_INVERSE_SQUARE, params, c, w, np.zeros(3)) == pytest.approx(1.0, rel=1e-15)
    assert attenuation(ATT_INVERSE_SQUARE, params, c, w, np.array([0.0, 0.0, -4.0])) == pytest.approx(0.25, rel=1e-15)
    assert attenuation(ATT_NONE, params, c, w, np.array([0.0, 0.0, -4.0])) == 1.0
    # through shade: straight overhead (N . L = 1), no specular, at 2 d_ref -> a quarter of the diffuse
    far = one_pixel((0, 0, -4), (0, 0, 1), (1, 1, 0), [(c, w, RGB, ATT_INVERSE_SQUARE, params, 0.0)], ks=(0, 0, 0))
    np.testing.assert_allclose(far, AMBIENT * KD + RGB * KD * 0.25, rtol=1e-12)


def test_spot_cone():
    outer, inner = np.cos(np.radians(30)), np.cos(np.radians(25))
    params, c, w = np.array([outer, inner, 0.0]), np.zeros(3), np.array([0.0, 0.0, -1.0])

    def at(deg, dist=3.0):
        t = np.radians(deg)
        return attenuation(ATT_SPOT, params, c, w, dist * np.array([np.sin(t), 0.0, -np.cos(t)]))

    assert [at(0), at(10), at(24.9), at(25 - 1e-9)] == [1.0, 1.0, 1.0, 1.0]  # inside the inner cone
    assert [at(30 + 1e-9), at(31), at(60), at(120)] == [0.0, 0.0, 0.0, 0.0]  # outside the outer cone
    ramp = [at(d) for d in np.linspace(25, 30, 51)]
    assert all(a >= b for a, b in zip(ramp, ramp[1:])) and ramp[0] == pytest.approx(1) and ramp[-1] == pytest.approx(0)
    assert 0 < ramp[25] < 1
    # smoothstep(1/2) = 1/2 where cos(angle) is half-way between the two cosines
    mid = np.degrees(np.arccos(0.5 * (outer + inner)))
    assert at(mid) == pytest.approx(0.5, abs=1e-12)
    assert at(mid, dist=100.0) == pytest.approx(0.5, abs=1e-12)  # depends on the angle only
    # a hard spot (no softness): 1 up to the angle, 0 beyond
    hard = np.array([outer, outer, 0.0])
    assert attenuation(ATT_SPOT, hard, c, w, np.array([0.0, 0.0, -1.0])) == 1.0
    assert attenuation(ATT_SPOT, hard, c, w, np.array([np.sin(0.53), 0.0, -np.cos(0.53)])) == 0.0


# ------------------------------------------------------------------ colour
def test_light_rgb_of_colour_temperatures():
    daylight = lbc.light_rgb({"temperature": 6504.0})
    assert daylight.max() == 1.0 and np.all(daylight > 0.94)
    # a 6504 K black body is not D65: D65 lies about 0.0032 above the Planckian locus in CIE 1960 uv
    uv = colour.xy_to_UCS_uv
    duv = np.linalg.norm(uv(lbc.temperature_xy(6504.0)) - uv(lbc.illuminant_xy("D65")))
    assert duv == pytest.approx(0.0032, abs=2e-4)
    tungsten = lbc.light_rgb({"temperature": 2856.0})
    assert tungsten[0] == 1.0 and tungsten[0] > tungsten[1] > tungsten[2] > 0
    np.testing.assert_allclose(tungsten, lbc.light_rgb({"illuminant": "A"}), atol=2e-3)  # A is a 2856 K black body
    warm, hot = lbc.light_rgb({"temperature": 1000.0}), lbc.light_rgb({"temperature": 25000.0})
    assert np.all(warm >= 0) and warm[2] == 0.0  # out of the sRGB gamut: clipped
    assert hot[2] == 1.0 and hot[0] < hot[1] < hot[2]


def test_light_rgb_of_illuminants_and_power():
    np.testing.assert_allclose(lbc.light_rgb({"illuminant": "D65"}), 1.0, atol=1e-3)
    np.testing.assert_array_equal(lbc.light_rgb({}), [1.0, 1.0, 1.0])
    np.testing.assert_array_equal(lbc.light_rgb({"power": 2.5}), [2.5, 2.5, 2.5])
    for c in ({"illuminant": "FL2"}, {"temperature": 3200.0}):
        np.testing.assert_allclose(lbc.light_rgb({**c, "power": 3.0}), 3.0 * lbc.light_rgb(c), rtol=1e-15)
    np.testing.assert_array_equal(lbc.light_rgb({"illuminant": "F2"}), lbc.light_rgb({"illuminant": "FL2"}))
    with pytest.raises(SceneError, match=r"<arrays>: light\.illuminant: unknown illuminant 'D66'; allowed: A, .*D65"):
        lbc.light_rgb({"illuminant": "D66"})


def test_encode_srgb_known_values():
    x = np.array([[[0.0, 1.0, 0.5], [-0.2, 1.7, 0.001], [0.0031308, 0.01, 0.25]]])
    # 0.5 -> 1.055 * 0.5^(1/2.4) - 0.055 = 0.7354 -> 187.5 -> 188; 0.001 -> 12.92e-3 * 255 = 3.29 -> 3;
    # 0.01 -> 0.0999 -> 25.46 -> 25; 0.25 -> 0.5371 -> 136.97 -> 137
    assert lbc.encode_srgb(x).tolist() == [[[0, 255, 188], [0, 255, 3], [10, 25, 137]]]
    assert lbc.encode_srgb(x).dtype == np.uint8
    # at the boundary 0.0031308 both pieces give 0.04045 (-> 10.3 -> 10)
    b = 0.0031308
    assert 12.92 * b == pytest.approx(1.055 * b ** (1 / 2.4) - 0.055, abs=1e-7)
    assert lbc.encode_srgb(np.array([b - 1e-7, b, b + 1e-7])).tolist() == [10, 10, 10]


def test_decode_encode_round_trip():
    codes = np.arange(256, dtype=np.uint8)
    lin = lbc.decode_srgb(codes)
    assert lin[0] == 0.0 and lin[-1] == pytest.approx(1.0) and np.all(np.diff(lin) > 0)
    np.testing.assert_array_equal(lbc.encode_srgb(lin), codes)
    x = np.random.default_rng(3).random(10_000)
    back = lbc.decode_srgb(lbc.encode_srgb(x))
    step = np.diff(lin).max()  # the widest gap between neighbouring codes, in linear light
    assert np.abs(back - x).max() <= step / 2 + 1e-12


# Sharma, Wu & Dalal (2005), Table 1: (L1, a1, b1), (L2, a2, b2), ΔE00
SHARMA = [
    ((50.0, 2.6772, -79.7751), (50.0, 0.0, -82.7485), 2.0425),
    ((50.0, 3.1571, -77.2803), (50.0, 0.0, -82.7485), 2.8615),
    ((50.0, 0.0, 0.0), (50.0, -1.0, 2.0), 2.3669),
    ((50.0, 2.5, 0.0), (73.0, 25.0, -18.0), 27.1492),
    ((60.2574, -34.0099, 36.2677), (60.4626, -34.1751, 39.4387), 1.2644),
]


@pytest.mark.parametrize("lab1, lab2, expected", SHARMA)
def test_colour_science_ciede2000_matches_sharma(lab1, lab2, expected):
    assert colour.delta_E(lab1, lab2, method="CIE 2000") == pytest.approx(expected, abs=5e-5)
    assert colour.delta_E(lab2, lab1, method="CIE 2000") == pytest.approx(expected, abs=5e-5)


def test_ciede2000_of_images():
    rng = np.random.default_rng(11)
    a = rng.integers(0, 256, (6, 9, 3)).astype(np.uint8)
    b = rng.integers(0, 256, (6, 9, 3)).astype(np.uint8)
    assert lbc.ciede2000(a, a).shape == (6, 9) and np.all(lbc.ciede2000(a, a) == 0)
    np.testing.assert_allclose(lbc.ciede2000(a, b), lbc.ciede2000(b, a), rtol=1e-12)
    assert np.all(lbc.ciede2000(a, b)[np.any(a != b, axis=-1)] > 0)
    # white is Lab (100, 0, 0) and black (0, 0, 0); with a = b = 0 and mean L = 50, ΔE00 = ΔL = 100.
    # (White's a, b are ~0.008, not 0: IEC 61966-2-1's 4-decimal RGB -> XYZ matrix maps (1, 1, 1) to
    # a white within 1e-4 of D65's xy.)
    white, black = np.full((1, 1, 3), 255, np.uint8), np.zeros((1, 1, 3), np.uint8)
    np.testing.assert_allclose(lbc.srgb_to_lab(white), [[[100.0, 0.0, 0.0]]], atol=1e-2)
    assert lbc.ciede2000(white, black)[0, 0] == pytest.approx(100.0, abs=1e-2)
    with pytest.raises(LbvizError, match="same shape"):
        lbc.ciede2000(a, b[:3])


def test_box_downsample():
    np.testing.assert_allclose(lbc.box_downsample(np.full((6, 8, 3), 0.37), 2), np.full((3, 4, 3), 0.37), rtol=1e-15)
    j, i = np.indices((4, 6))
    checker = np.repeat(((i + j) % 2).astype(float)[..., None], 3, -1)
    np.testing.assert_array_equal(lbc.box_downsample(checker, 2), np.full((2, 3, 3), 0.5))
    ramp = np.arange(16.0).reshape(4, 4)
    np.testing.assert_array_equal(lbc.box_downsample(ramp, 2), [[2.5, 4.5], [10.5, 12.5]])
    np.testing.assert_array_equal(lbc.box_downsample(ramp, 1), ramp)
    with pytest.raises(LbvizError, match="not a multiple of k = 3"):
        lbc.box_downsample(ramp, 3)
