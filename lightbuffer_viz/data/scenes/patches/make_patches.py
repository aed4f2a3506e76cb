"""Write the control nets of the paper-like scene's three patches (dome.toml, saddle.toml, arch.toml).

Run from anywhere: ``python data/scenes/patches/make_patches.py``.  The nets are in the patches'
own coordinates; data/scenes/paper_like.toml places them (translate, rotate_deg), as the old
``bump`` / ``saddle`` / ``arch`` primitives were placed.

* dome: 0.9 x 0.9, rim at z = 0, apex z = 0.4 at (u, v) = (1/2, 1/2).  Its heights are separable,
  z_ij = 0.4 c_i c_j, so the surface is z = 0.4 f(u) f(v) with f the cubic B-spline of
  c = (0, 0, 0, p, q, p, 0, 0, 0) (zero with zero slope at the rim), p and q a least-squares fit
  of the old bump's cos^2(pi s), scaled so f(1/2) = 1.  0 < p < q, so f rises then falls (variation
  diminishing): the apex is the highest point of the patch, and a vertex of every subdivision (the
  centre is a span corner).
* saddle: 0.8 x 0.8, z = 4 * 0.2 * s * t (s, t in [-1/2, 1/2]); bilinear functions are B-splines
  of linear control values, so this one net is exact.
* arch: 1.0 wide, 0.7 deep, 0.45 tall half-ellipse along y, standing on z = 0: a least-squares
  fit of the cross-section whose end control points are set so the feet lie exactly on z = 0.
"""

from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def basis(a):
    return np.stack([(1 - a) ** 3, 3 * a ** 3 - 6 * a ** 2 + 4, -3 * a ** 3 + 3 * a ** 2 + 3 * a + 1, a ** 3], -1) / 6


def collocation(u, n):
    """(len(u), n) matrix: curve values at normalised parameters u of n control values."""
    spans = n - 3
    s = np.clip(u, 0, 1) * spans
    i = np.minimum(np.floor(s).astype(int), spans - 1)
    a = s - i
    m = np.zeros((len(u), n))
    b = basis(a)
    for k in range(4):
        m[np.arange(len(u)), i + k] = b[:, k]
    return m


def linear_values(lo, hi, n):
    """Control values whose uniform cubic B-spline runs linearly from lo (u = 0) to hi (u = 1)."""
    step = (hi - lo) / (n - 3)
    return lo + step * (np.arange(n) - 1)


def dome(n=9, size=0.9, height=0.4):
    # c = (0, 0, 0, p, q, p, 0, 0, 0): f = 0 with zero slope at the rim; p, q fitted to cos^2
    u = np.linspace(0, 1, 401)
    a = collocation(u, n)
    p, q = np.linalg.lstsq(np.stack([a[:, 3] + a[:, 5], a[:, 4]], 1), np.cos(np.pi * (u - 0.5)) ** 2, rcond=None)[0]
    c = np.array([0, 0, 0, p, q, p, 0, 0, 0], float)
    c /= collocation(np.array([0.5]), n)[0] @ c
    assert 0 < c[3] < c[4], c
    x = linear_values(-size / 2, size / 2, n)
    X, Y = np.meshgrid(x, x, indexing="ij")
    return np.stack([X, Y, height * np.outer(c, c)], -1)


def saddle(size=0.8, height=0.2):
    s = linear_values(-0.5, 0.5, 4)
    S, T = np.meshgrid(s, s, indexing="ij")
    return np.stack([S * size, T * size, 4 * height * S * T], -1)


def arch(m=7, n=5, width=1.0, depth=0.7, height=0.45):
    u = np.linspace(0, 1, 401)
    ang = np.pi * u
    target = np.stack([-0.5 * width * np.cos(ang), height * np.sin(ang)], -1)
    a = collocation(u, m)
    xz = np.linalg.lstsq(a, target, rcond=None)[0]
    # feet exactly at (-w/2, 0) and (w/2, 0): (P0 + 4 P1 + P2) / 6 = foot
    xz[0] = 6 * target[0] - 4 * xz[1] - xz[2]
    xz[-1] = 6 * target[-1] - 4 * xz[-2] - xz[-3]
    y = linear_values(-depth / 2, depth / 2, n)
    net = np.empty((m, n, 3))
    net[:, :, 0] = xz[:, 0, None]
    net[:, :, 1] = y[None, :]
    net[:, :, 2] = xz[:, 1, None]
    return net


def write(name, net, description):
    rows = []
    for row in net:
        rows.append("  [" + ", ".join("[" + ", ".join(repr(v) for v in (round(float(p[0]), 12) + 0.0, round(float(p[1]), 12) + 0.0, float(p[2]))) + "]" for p in row) + "],")
    text = (f"# {description}\n# Written by make_patches.py: a {net.shape[0]} x {net.shape[1]} control net "
            "(rows along u, points along v) of a uniform bicubic B-spline.\n"
            f'description = "{description}"\ncontrol_points = [\n' + "\n".join(rows) + "\n]\n")
    (HERE / f"{name}.toml").write_text(text)


if __name__ == "__main__":
    write("dome", dome(), "A dome 0.9 x 0.9 across, rim at z = 0, apex 0.4 high")
    write("saddle", saddle(), "A hyperbolic paraboloid 0.8 x 0.8, z = 0.8 s t")
    write("arch", arch(), "A half-elliptic arch 1.0 wide, 0.7 deep, 0.45 tall, feet on z = 0")
