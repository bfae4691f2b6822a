#!/usr/bin/env python3
"""Deterministic generator of synthetic oxy-fuel cutting frames (8-bit RGB PNG).

Usage:
    python3 testdata/make_frames.py OUTDIR                  # committed fixture set
    python3 testdata/make_frames.py OUTDIR --seed 2 --count 200 --any-size --no-special   # blind set
    python3 testdata/make_frames.py OUTDIR --exact60        # integer-centroid set

Every frame is meant to be evaluated with the centroid (80.25, 60.5) (the
``--exact60`` set uses (80, 60) instead, see README.md).  Frames are at least
160x120; bigger frames only extend to the right and bottom, so the pool stays
around the same point.

Frames are drawn as a class map first (0 black, 1 red, 2 green, 3 blue) with
cv2 fillPoly / ellipse / circle / line (never anti-aliased), then coloured:

    blue   all channels > 200          (e.g. R,G in 225..255, B in 210..255)
    green  R > 200, G > 200, B < 200
    red    R > 200, G <= 200, B <= 200
    black  every channel < 60

Noise never moves a value across the 200 cutoff, so the class map is exactly
what a segmentation with thresholds 200,200,200 must recover.  A few frames
("cutoff_*") use values of exactly 200 (OFF) and 201 (ON) on purpose.
"""

import argparse
import math
import os
import sys

import cv2
import numpy as np

BLACK, RED, GREEN, BLUE = 0, 1, 2, 3
CX, CY = 80.25, 60.5  # centroid used for the whole fixture set

FLAT = {
    BLACK: (10, 8, 6),
    RED: (225, 90, 30),
    GREEN: (235, 225, 110),
    BLUE: (245, 240, 232),
}

# Inclusive value ranges per class and channel for noisy frames.
NOISE_RANGES = {
    BLUE: ((225, 255), (225, 255), (210, 255)),
    GREEN: ((205, 255), (205, 255), (40, 190)),
    RED: ((205, 255), (30, 190), (0, 150)),
}
# "tight" noise hugs the cutoff from both sides: ON is 201..255, OFF is 0..200.
TIGHT_RANGES = {
    BLUE: ((201, 255), (201, 255), (201, 255)),
    GREEN: ((201, 255), (201, 255), (0, 200)),
    RED: ((201, 255), (0, 200), (0, 200)),
}


# --------------------------------------------------------------------------
# drawing helpers (all operate on class maps / uint8 masks)
# --------------------------------------------------------------------------

def blank(w, h):
    return np.zeros((h, w), np.uint8)


def ipt(x, y):
    return (int(round(x)), int(round(y)))


def disc_mask(w, h, cx, cy, r):
    m = blank(w, h)
    cv2.circle(m, ipt(cx, cy), int(round(r)), 1, -1, lineType=cv2.LINE_8)
    return m


def ellipse_mask(w, h, cx, cy, ax, ay, angle=0.0):
    m = blank(w, h)
    cv2.ellipse(m, ipt(cx, cy), (max(0, int(round(ax))), max(0, int(round(ay)))),
                float(angle), 0, 360, 1, -1, lineType=cv2.LINE_8)
    return m


def poly_mask(w, h, pts):
    m = blank(w, h)
    p = np.round(np.asarray(pts, np.float64)).astype(np.int32).reshape(-1, 1, 2)
    cv2.fillPoly(m, [p], 1, lineType=cv2.LINE_8)
    return m


def rect_mask(w, h, x0, y0, x1, y1):
    """Inclusive pixel rectangle, clipped to the frame."""
    m = blank(w, h)
    m[max(0, y0):max(0, y1 + 1), max(0, x0):max(0, x1 + 1)] = 1
    return m


def radial_pts(cx, cy, radius_fn, n=72):
    th = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = radius_fn(th)
    return np.stack([cx + r * np.cos(th), cy + r * np.sin(th)], axis=1)


def kernel(r):
    r = int(r)
    return cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (2 * r + 1, 2 * r + 1))


def paint(cls, mask, value):
    """Raise the class of every masked pixel to at least `value`."""
    sel = mask.astype(bool)
    cls[sel] = np.maximum(cls[sel], value)


def put(cls, mask, value):
    """Overwrite the class of every masked pixel."""
    cls[mask.astype(bool)] = value


def layered(cls, core, green_w, red_w):
    """Blue core with a green band of width green_w and a red band of red_w."""
    core = core.astype(np.uint8)
    if green_w + red_w > 0:
        paint(cls, cv2.dilate(core, kernel(green_w + red_w)), RED)
    if green_w > 0:
        paint(cls, cv2.dilate(core, kernel(green_w)), GREEN)
    paint(cls, core, BLUE)


def line(cls, p0, p1, value, thickness=1):
    cv2.line(cls, ipt(*p0), ipt(*p1), int(value), int(thickness), lineType=cv2.LINE_8)


# --------------------------------------------------------------------------
# colouring
# --------------------------------------------------------------------------

def colourise(cls, rng, mode="flat", bg_max=59):
    """Class map -> RGB uint8.  mode: flat | fg | full | tight."""
    h, w = cls.shape
    rgb = np.zeros((h, w, 3), np.uint8)
    for c in (BLACK, RED, GREEN, BLUE):
        sel = cls == c
        n = int(sel.sum())
        if n == 0:
            continue
        if c == BLACK:
            if mode in ("full", "tight"):
                rgb[sel] = rng.integers(0, bg_max + 1, size=(n, 3), dtype=np.int64).astype(np.uint8)
            else:
                rgb[sel] = FLAT[BLACK]
            continue
        if mode == "flat":
            rgb[sel] = FLAT[c]
            continue
        ranges = TIGHT_RANGES[c] if mode == "tight" else NOISE_RANGES[c]
        vals = np.stack([rng.integers(lo, hi + 1, size=n) for lo, hi in ranges], axis=1)
        rgb[sel] = vals.astype(np.uint8)
    return rgb


def check_classes(rgb, cls):
    """Assert the colours segment back to exactly the intended class map."""
    r, g, b = (rgb[..., i] > 200 for i in range(3))
    got = np.where(b, BLUE, np.where(g, GREEN, np.where(r, RED, BLACK)))
    assert np.array_equal(got, cls), "colouring crossed a cutoff"


# --------------------------------------------------------------------------
# random pools
# --------------------------------------------------------------------------

def rand_bands(rng):
    if rng.random() < 0.1:
        return 0, 0
    return int(rng.integers(1, 7)), int(rng.integers(1, 9))


def rand_core(rng, w, h, cx, cy, rmax, shape):
    r = float(rng.uniform(5, rmax))
    if shape == "ellipse":
        return ellipse_mask(w, h, cx, cy, r, r * rng.uniform(0.35, 1.0), rng.uniform(0, 180))
    if shape == "polygon":
        n = int(rng.integers(3, 10))
        th = np.sort(rng.uniform(0, 2 * np.pi, n))
        rr = r * rng.uniform(0.5, 1.0, n)
        pts = np.stack([cx + rr * np.cos(th), cy + rr * np.sin(th)], axis=1)
        return poly_mask(w, h, pts)
    if shape == "lobed":
        k = int(rng.integers(2, 7))
        a = rng.uniform(0.15, 0.6)
        b = rng.uniform(0.0, 0.25)
        ph1, ph2 = rng.uniform(0, 2 * np.pi, 2)
        k2 = int(rng.integers(3, 11))
        fn = lambda t: r * (1 + a * np.sin(k * t + ph1) + b * np.sin(k2 * t + ph2)) / (1 + a + b)
        return poly_mask(w, h, radial_pts(cx, cy, fn, n=int(rng.integers(24, 120))))
    if shape == "crescent":
        m = disc_mask(w, h, cx, cy, r)
        ang = rng.uniform(0, 2 * np.pi)
        off = r * rng.uniform(0.3, 0.9)
        hole = disc_mask(w, h, cx + off * math.cos(ang), cy + off * math.sin(ang), r * rng.uniform(0.6, 1.0))
        m[hole.astype(bool)] = 0
        return m
    raise ValueError(shape)


def add_sparks(cls, rng, cx, cy, n, dmin=15, dmax=150):
    h, w = cls.shape
    for _ in range(n):
        ang = rng.uniform(0, 2 * np.pi)
        d = rng.uniform(dmin, dmax)
        x0, y0 = cx + d * math.cos(ang), cy + d * math.sin(ang)
        ln = rng.uniform(2, 16)
        a2 = ang + rng.normal(0, 0.4)  # mostly radial, like ejected sparks
        x1, y1 = x0 + ln * math.cos(a2), y0 + ln * math.sin(a2)
        t = int(rng.choice([1, 1, 1, 2, 3]))
        val = int(rng.choice([BLUE, BLUE, BLUE, GREEN, RED]))
        if rng.random() < 0.3 and val == BLUE:
            line(cls, (x0, y0), (x1, y1), RED, t + 2)
        tmp = blank(w, h)
        line(tmp, (x0, y0), (x1, y1), 1, t)
        put(cls, tmp, val)


def random_frame(rng, w, h, kind):
    cls = blank(w, h)
    if rng.random() < 0.85:
        cx, cy = CX + rng.normal(0, 8), CY + rng.normal(0, 8)
    else:
        ang, d = rng.uniform(0, 2 * np.pi), rng.uniform(30, 110)
        cx, cy = CX + d * math.cos(ang), CY + d * math.sin(ang)
    rmax = 45 if min(w, h) > 120 else 35
    gw, rw = rand_bands(rng)

    if kind in ("ellipse", "polygon", "lobed", "crescent"):
        layered(cls, rand_core(rng, w, h, cx, cy, rmax, kind), gw, rw)
    elif kind == "sparks":
        shape = str(rng.choice(["ellipse", "polygon", "lobed"]))
        layered(cls, rand_core(rng, w, h, cx, cy, rmax * 0.7, shape), gw, rw)
        add_sparks(cls, rng, cx, cy, int(rng.integers(3, 25)), dmin=25)
    elif kind == "blobs":
        for _ in range(int(rng.integers(2, 6))):
            bx = rng.uniform(0, w)
            by = rng.uniform(0, h)
            if rng.random() < 0.5:
                bx, by = CX + rng.normal(0, 35), CY + rng.normal(0, 30)
            shape = str(rng.choice(["ellipse", "polygon", "lobed"]))
            layered(cls, rand_core(rng, w, h, bx, by, 25, shape), *rand_bands(rng))
    elif kind == "mixed":
        shape = str(rng.choice(["ellipse", "polygon", "lobed", "crescent"]))
        layered(cls, rand_core(rng, w, h, cx, cy, rmax, shape), gw, rw)
        for _ in range(int(rng.integers(1, 4))):
            bx, by = rng.uniform(0, w), rng.uniform(0, h)
            layered(cls, rand_core(rng, w, h, bx, by, 20, "ellipse"), *rand_bands(rng))
        add_sparks(cls, rng, cx, cy, int(rng.integers(0, 12)))
    elif kind == "edge":
        side = int(rng.integers(0, 8))
        ex = [0, w - 1, rng.uniform(0, 160), rng.uniform(0, 160), 0, w - 1, 0, w - 1][side]
        ey = [rng.uniform(0, 120), rng.uniform(0, 120), 0, h - 1, 0, 0, h - 1, h - 1][side]
        shape = str(rng.choice(["ellipse", "polygon", "lobed"]))
        layered(cls, rand_core(rng, w, h, ex, ey, 70, shape), gw, rw)
    elif kind == "ring":
        ro = rng.uniform(15, 70)
        ri = ro * rng.uniform(0.3, 0.85)
        m = disc_mask(w, h, cx, cy, ro)
        m[disc_mask(w, h, cx, cy, ri).astype(bool)] = 0
        layered(cls, m, gw, rw)
        if rng.random() < 0.5:  # nested blob in the hole
            layered(cls, disc_mask(w, h, cx + rng.normal(0, 3), cy + rng.normal(0, 3), ri * rng.uniform(0.2, 0.7)), 0, 0)
    elif kind == "salt":
        layered(cls, rand_core(rng, w, h, cx, cy, rmax, "ellipse"), gw, rw)
        n = int(w * h * rng.uniform(0.001, 0.02))
        ys, xs = rng.integers(0, h, n), rng.integers(0, w, n)
        cls[ys, xs] = BLUE
    elif kind == "lines":
        for _ in range(int(rng.integers(1, 5))):
            p0 = (CX + rng.normal(0, 30), CY + rng.normal(0, 25))
            if rng.random() < 0.5:
                p1 = (p0[0] + rng.uniform(-60, 60), p0[1])
                if rng.random() < 0.5:
                    p1 = (p0[0], p0[1] + rng.uniform(-50, 50))
            else:
                p1 = (p0[0] + rng.uniform(-60, 60), p0[1] + rng.uniform(-50, 50))
            line(cls, p0, p1, BLUE, 1)
            if rng.random() < 0.4:  # turn it into an L / V
                p2 = (p1[0] + rng.uniform(-40, 40), p1[1] + rng.uniform(-40, 40))
                line(cls, p1, p2, BLUE, 1)
    elif kind == "twins":
        s = int(rng.integers(3, 20))
        dy = int(rng.integers(s + 2, 50))
        x0 = int(round(CX + rng.normal(0, 10))) - s // 2
        # rows symmetric about y = 60.5 -> equal distance, identical area
        y_top = int(math.floor(CY - dy)) - s + 1
        y_bot = int(math.ceil(CY + dy)) + (int(rng.integers(0, 4)) if rng.random() < 0.5 else 0)
        layered(cls, rect_mask(w, h, x0, y_top, x0 + s - 1, y_top + s - 1), 1, 2)
        layered(cls, rect_mask(w, h, x0, y_bot, x0 + s - 1, y_bot + s - 1), 1, 2)
    else:
        raise ValueError(kind)

    # bigger frames: extra blobs in the area beyond the 160x120 window
    if (w > 160 or h > 120) and rng.random() < 0.6:
        for _ in range(int(rng.integers(1, 4))):
            bx = rng.uniform(150, w) if w > 160 else rng.uniform(0, w)
            by = rng.uniform(0, h) if w > 160 else rng.uniform(110, h)
            shape = str(rng.choice(["ellipse", "polygon", "lobed"]))
            layered(cls, rand_core(rng, w, h, bx, by, min(90, max(w, h) / 5), shape), *rand_bands(rng))
    return cls


KINDS = ["ellipse", "polygon", "lobed", "crescent", "sparks", "blobs", "mixed"]
EXTRA_KINDS = ["edge", "ring", "salt", "lines", "twins"]


# --------------------------------------------------------------------------
# special cases (fixed geometry, centroid (80.25, 60.5))
# --------------------------------------------------------------------------

def special_frames(rng):
    """Yield (name, rgb) for every hand-designed case."""
    W, H = 160, 120

    def flat(cls):
        return colourise(cls, rng, "flat")

    # --- tiny shapes with hand-checkable areas -------------------------
    c = blank(W, H); put(c, rect_mask(W, H, 78, 58, 82, 62), BLUE)
    yield "square_5x5", flat(c)                      # contourArea 16
    c = blank(W, H); put(c, rect_mask(W, H, 70, 50, 89, 69), BLUE)
    yield "square_20x20", flat(c)                    # 19*19 = 361
    c = blank(W, H); put(c, rect_mask(W, H, 80, 60, 81, 61), BLUE)
    yield "square_2x2", flat(c)                      # area 1
    c = blank(W, H); put(c, rect_mask(W, H, 80, 60, 80, 60), BLUE)
    yield "single_pixel", flat(c)
    c = blank(W, H); layered(c, rect_mask(W, H, 80, 60, 80, 60), 2, 3)
    yield "single_pixel_with_bands", flat(c)
    c = blank(W, H); put(c, rect_mask(W, H, 80, 60, 81, 60), BLUE)
    yield "two_pixels", flat(c)
    c = blank(W, H); c[60, 80] = c[60, 81] = c[61, 80] = BLUE
    yield "three_pixels_L", flat(c)
    c = blank(W, H); c[59, 80] = c[60, 81] = c[61, 80] = c[60, 79] = BLUE
    yield "four_pixels_diamond", flat(c)             # 8-connected ring of 4, area 2

    # --- one-pixel lines ----------------------------------------------
    c = blank(W, H); line(c, (40, 60), (120, 60), BLUE)
    yield "line_horizontal", flat(c)
    c = blank(W, H); line(c, (80, 10), (80, 110), BLUE)
    yield "line_vertical", flat(c)
    c = blank(W, H); line(c, (40, 20), (120, 100), BLUE)
    yield "line_diagonal", flat(c)
    c = blank(W, H); line(c, (40, 100), (120, 20), BLUE)
    yield "line_antidiagonal", flat(c)
    c = blank(W, H); line(c, (60, 10), (100, 110), BLUE)
    yield "line_slanted", flat(c)                    # rasterised, not collinear
    c = blank(W, H); line(c, (60, 30), (60, 90), BLUE); line(c, (60, 90), (110, 90), BLUE)
    yield "line_L", flat(c)
    c = blank(W, H); line(c, (40, 20), (80, 60), BLUE); line(c, (80, 60), (120, 20), BLUE)
    yield "line_V", flat(c)
    c = blank(W, H)
    line(c, (50, 40), (110, 40), RED, 5); line(c, (50, 40), (110, 40), GREEN, 3); line(c, (50, 40), (110, 40), BLUE, 1)
    yield "line_horizontal_with_bands", flat(c)
    c = blank(W, H); line(c, (50, 60), (110, 60), BLUE, 2)
    yield "line_horizontal_2px", flat(c)

    # --- edges and corners (160x120: all within 60 px) ------------------
    for name, (ex, ey, ax, ay) in {
        "edge_left": (0, 60, 25, 30),
        "edge_right": (159, 60, 45, 30),
        "edge_top": (80, 0, 30, 25),
        "edge_bottom": (80, 119, 30, 25),
        "corner_top_left": (0, 0, 55, 55),
        "corner_top_right": (159, 0, 55, 55),
        "corner_bottom_left": (0, 119, 55, 55),
        "corner_bottom_right": (159, 119, 55, 55),
    }.items():
        c = blank(W, H); layered(c, ellipse_mask(W, H, ex, ey, ax, ay), 3, 4)
        yield name, flat(c)
    c = blank(W, H); layered(c, poly_mask(W, H, [(80, 0), (159, 60), (80, 119), (0, 60)]), 0, 0)
    yield "diamond_touching_all_edges", flat(c)
    c = blank(W, H); layered(c, rect_mask(W, H, 0, 0, 159, 40), 3, 4)
    yield "block_top_rows_touching_three_edges", flat(c)
    c = blank(W, H); layered(c, rect_mask(W, H, 0, 50, 159, 69), 3, 4)
    yield "full_rows", flat(c)                       # 159*19
    c = blank(W, H); put(c, rect_mask(W, H, 0, 60, 159, 60), BLUE)
    yield "full_row_single", flat(c)                 # a 1-px line: no pool
    c = blank(W, H); layered(c, rect_mask(W, H, 75, 0, 84, 119), 3, 4)
    yield "full_columns", flat(c)
    W2, H2 = 320, 240
    c = blank(W2, H2); layered(c, ellipse_mask(W2, H2, 319, 120, 40, 50), 3, 4)
    yield "edge_right_far_320x240", flat(c)          # beyond 60 px: no pool
    c = blank(W2, H2); layered(c, ellipse_mask(W2, H2, 319, 239, 60, 60), 3, 4)
    layered(c, ellipse_mask(W2, H2, 80, 60, 8, 6), 2, 2)
    yield "corner_far_large_vs_centre_small_320x240", flat(c)

    # --- whole-frame cases --------------------------------------------
    yield "all_black", np.zeros((H, W, 3), np.uint8)
    yield "all_white", np.full((H, W, 3), 255, np.uint8)
    yield "all_white_320x240", np.full((H2, W2, 3), 255, np.uint8)
    c = np.full((H, W), GREEN, np.uint8)
    yield "all_green", flat(c)
    c = np.full((H, W), RED, np.uint8)
    yield "all_red", flat(c)
    c = np.full((H, W), BLUE, np.uint8)
    yield "all_blue_noisy_tight", colourise(c, rng, "tight")  # no black: bg noise unused

    # --- rings and nesting ----------------------------------------------
    # Closed ring whose hole holds every point within 60.45 px of the
    # centroid (nearest blue pixel is (80, 0) at 60.5005 px).  With the
    # centroid fixed at y = 60.5 the ring can only close through row 0.
    m = ellipse_mask(W2, H2, 80, 95, 78, 100)
    hole = ellipse_mask(W2, H2, 80, 100, 66, 85)
    yy, xx = np.mgrid[0:H2, 0:W2]
    hole[(xx - CX) ** 2 + (yy - CY) ** 2 <= 60.45 ** 2] = 1
    m[hole.astype(bool)] = 0
    c = blank(W2, H2); layered(c, m, 2, 3)
    yield "ring_hole_contains_centroid_inner_gt60_320x240", flat(c)
    c2 = c.copy()
    yield "ring_hole_contains_centroid_inner_gt60_noisy_320x240", colourise(c2, rng, "fg")
    m = disc_mask(W2, H2, 80, 78, 76)
    m[disc_mask(W2, H2, 80, 78, 64).astype(bool)] = 0
    c = blank(W2, H2); layered(c, m, 2, 3)
    yield "ring_annulus_inner_r64_offcentre_320x240", flat(c)
    m = disc_mask(W, H, 80, 60, 40)
    m[disc_mask(W, H, 80, 60, 25).astype(bool)] = 0
    c = blank(W, H); layered(c, m, 2, 3)
    yield "ring_annulus_around_centroid", flat(c)
    m = disc_mask(W, H, 80, 60, 50)
    m[disc_mask(W, H, 80, 60, 35).astype(bool)] = 0
    c = blank(W, H); layered(c, m, 2, 3); layered(c, disc_mask(W, H, 80, 60, 15), 2, 3)
    yield "nested_disc_in_ring_hole", flat(c)
    c = blank(W, H)
    for ro, ri in ((56, 46), (36, 26)):
        m = disc_mask(W, H, 80, 60, ro); m[disc_mask(W, H, 80, 60, ri).astype(bool)] = 0
        layered(c, m, 1, 2)
    layered(c, disc_mask(W, H, 80, 60, 10), 1, 2)
    yield "nested_rings_and_disc", flat(c)
    m = disc_mask(W, H, 40, 60, 35)
    m[disc_mask(W, H, 40, 60, 22).astype(bool)] = 0
    c = blank(W, H); layered(c, m, 1, 2); layered(c, disc_mask(W, H, 40, 60, 17), 1, 2)
    layered(c, ellipse_mask(W, H, 120, 60, 30, 25), 1, 2)
    yield "nested_ring_left_vs_bigger_blob_right", flat(c)
    m = disc_mask(W, H, 80, 60, 45)
    m[disc_mask(W, H, 80, 60, 40).astype(bool)] = 0
    m[55:66, 100:130] = 0  # cut the ring open -> the hole is no longer enclosed
    c = blank(W, H); layered(c, m, 1, 2); layered(c, disc_mask(W, H, 80, 60, 20), 1, 2)
    yield "broken_ring_with_disc_inside", flat(c)

    # --- competing blobs -------------------------------------------------
    # Tie-break cases.  A 20x10 rectangle and a "T" (bar 21x5 + stem 6x19)
    # both have contourArea 171 (each concave corner of the traced 8-connected
    # contour is cut diagonally, adding 0.5) but different hulls, so the CSV shows which
    # one won.  Rows are symmetric about y = 60.5: the nearest edges (row 29
    # and row 92) are both exactly 31.5 px from the centroid.
    def rect_top(y_bottom):            # 20 cols x 10 rows ending at y_bottom
        return rect_mask(W, H, 70, y_bottom - 9, 89, y_bottom)
    def t_bottom(y_top):               # bar on top (nearest), stem downwards
        m = rect_mask(W, H, 70, y_top, 90, y_top + 4)
        m |= rect_mask(W, H, 77, y_top + 4, 82, y_top + 22)
        return m
    def t_top(y_bottom):               # mirror image: stem upwards
        m = rect_mask(W, H, 70, y_bottom - 4, 90, y_bottom)
        m |= rect_mask(W, H, 77, y_bottom - 22, 82, y_bottom - 4)
        return m
    def rect_bottom(y_top):
        return rect_mask(W, H, 70, y_top, 89, y_top + 9)
    for name, parts in (
        ("equal_blobs_equal_distance", [rect_top(29), t_bottom(92)]),            # tie -> raster-first: rect
        ("equal_blobs_equal_distance_mirrored", [t_top(29), rect_bottom(92)]),   # tie -> raster-first: T
        ("equal_blobs_unequal_distance", [rect_top(25), t_bottom(92)]),          # 35.5 vs 31.5 -> T
        ("equal_blobs_unequal_distance_mirrored", [t_top(25), rect_bottom(92)]), # 35.5 vs 31.5 -> rect
        ("equal_blobs_identical_equal_distance", [rect_top(29), rect_bottom(92)]),
    ):
        c = blank(W, H)
        for p in parts:
            layered(c, p, 1, 2)
        yield name, flat(c)
    # left/right: a 10x20 rectangle (right col 29 -> 51.25 px) and a sideways
    # T (left col 131 -> 50.75 px), both contourArea 171.
    c = blank(W, H)
    layered(c, rect_mask(W, H, 20, 51, 29, 70), 1, 2)
    layered(c, rect_mask(W, H, 131, 51, 135, 71) | rect_mask(W, H, 135, 58, 153, 63), 1, 2)
    yield "equal_blobs_left_right_unequal_distance", flat(c)
    c = blank(W, H)
    layered(c, ellipse_mask(W, H, 80, 25, 12, 8), 1, 2)
    layered(c, ellipse_mask(W, H, 80, 96, 12, 8), 1, 2)  # mirror about 60.5
    yield "equal_ellipses_equal_distance", flat(c)
    c = blank(W2, H2)
    layered(c, disc_mask(W2, H2, 230, 160, 50), 3, 4)
    layered(c, disc_mask(W2, H2, 95, 70, 6), 2, 2)
    yield "far_large_vs_near_small_320x240", flat(c)
    c = blank(W2, H2)
    layered(c, disc_mask(W2, H2, 230, 160, 50), 3, 4)
    yield "far_large_only_320x240", flat(c)
    c = blank(W, H)
    layered(c, disc_mask(W, H, 80, 60, 12), 2, 3)
    layered(c, ellipse_mask(W, H, 125, 60, 20, 30), 2, 3)
    yield "near_small_vs_near_large", flat(c)

    # --- the max-distance boundary (centroid x = 80.25, y = 60.5) --------
    for name, (x0, x1) in (("dist_right_59.75_in", (140, 148)), ("dist_right_60.75_out", (141, 148)),
                           ("dist_left_59.25_in", (12, 21)), ("dist_left_60.25_out", (11, 20))):
        c = blank(W, H)
        layered(c, rect_mask(W, H, x0, 50, x1, 70), 0, 0)
        yield name, flat(c)
    for name, (y0, y1) in (("dist_top_60.5_out_320x240", (0, 0)),
                           ("dist_top_59.5_in_320x240", (0, 1)),
                           ("dist_bottom_59.5_in_320x240", (120, 130)),
                           ("dist_bottom_60.5_out_320x240", (121, 130))):
        c = blank(W2, H2)
        layered(c, rect_mask(W2, H2, 70, y0, 90, y1), 0, 0)
        yield name, flat(c)
    c = blank(W, H)
    layered(c, rect_mask(W, H, 140, 55, 145, 66), 0, 0)          # 59.75: in
    layered(c, rect_mask(W, H, 0, 30, 20, 90), 0, 0)             # 60.25: out, bigger
    yield "dist_small_in_vs_big_out", flat(c)

    # --- exact cutoff values ------------------------------------------
    c = blank(W, H)
    rgb = colourise(c, rng, "flat")
    rgb[55:65, 60:70] = (201, 201, 201)      # blue (all ON)
    rgb[50:70, 85:105] = (255, 255, 200)     # green: B == 200 is OFF
    rgb[80:100, 60:100] = (200, 200, 200)    # black: nothing ON
    rgb[20:30, 20:40] = (201, 200, 200)      # red
    rgb[20:30, 50:70] = (200, 201, 200)      # green (G ON, R OFF)
    rgb[20:25, 80:100] = (200, 200, 201)     # blue (B ON only), area 76 < 81
    rgb[20:25, 110:130] = (201, 200, 201)    # blue, area 76
    yield "cutoff_exact_200_off_201_on", rgb
    rgb = colourise(blank(W, H), rng, "flat")
    rgb[40:80, 50:110] = (200, 200, 200)
    rgb[45:75, 55:105] = (255, 255, 200)
    yield "cutoff_exact_200_only_no_pool", rgb
    rgb = colourise(blank(W, H), rng, "flat")
    rgb[40:80, 50:110] = (255, 255, 255)
    rgb[50:70, 60:100] = (201, 201, 200)     # a green window punched into blue
    yield "cutoff_exact_green_hole_in_blue", rgb
    c = blank(W, H); layered(c, ellipse_mask(W, H, 82, 61, 30, 22, 20), 4, 5)
    yield "cutoff_tight_noise_pool", colourise(c, rng, "tight", bg_max=20)

    # --- salt noise -------------------------------------------------------
    def isolated_salt(w, h, n):
        m = blank(w, h)
        placed = 0
        while placed < n:
            x, y = int(rng.integers(0, w)), int(rng.integers(0, h))
            if m[max(0, y - 1):y + 2, max(0, x - 1):x + 2].any():
                continue
            m[y, x] = 1
            placed += 1
        return m
    c = blank(W, H); put(c, isolated_salt(W, H, 400), BLUE)
    yield "salt_isolated_pixels", flat(c)
    c = blank(W2, H2); put(c, isolated_salt(W2, H2, 1500), BLUE)
    yield "salt_isolated_pixels_320x240", flat(c)
    c = blank(W, H); n = 600
    c[rng.integers(0, H, n), rng.integers(0, W, n)] = BLUE
    yield "salt_random_pixels_with_clusters", flat(c)
    c = blank(W, H); layered(c, ellipse_mask(W, H, 78, 62, 18, 12, 30), 2, 3)
    put(c, isolated_salt(W, H, 300), BLUE)
    yield "salt_isolated_with_pool", flat(c)
    c = blank(W, H); layered(c, ellipse_mask(W, H, 78, 62, 18, 12, 30), 2, 3)
    c[rng.integers(0, H, 500), rng.integers(0, W, 500)] = BLUE
    yield "salt_random_with_pool_noisy", colourise(c, rng, "full", bg_max=15)

    # --- concavity ----------------------------------------------------------
    c = blank(W, H)
    layered(c, poly_mask(W, H, [(50, 30), (110, 30), (110, 90), (95, 90), (95, 45), (65, 45), (65, 90), (50, 90)]), 2, 3)
    yield "u_shape_centroid_in_notch", flat(c)
    c = blank(W, H)
    fn = lambda t: 40 * (1 + 0.45 * np.cos(5 * t)) / 1.45
    layered(c, poly_mask(W, H, radial_pts(80, 60, fn, 100)), 2, 3)
    yield "star_five_lobes", flat(c)
    m = disc_mask(W, H, 80, 60, 35); m[disc_mask(W, H, 95, 60, 30).astype(bool)] = 0
    c = blank(W, H); layered(c, m, 2, 3)
    yield "crescent_centroid_outside", flat(c)

    # --- pools with sparks ----------------------------------------------
    c = blank(W, H); layered(c, ellipse_mask(W, H, 80, 62, 22, 15, 10), 3, 4)
    for (p0, p1) in (((30, 20), (38, 25)), ((130, 100), (140, 108)), ((120, 15), (126, 10)),
                     ((20, 100), (30, 96)), ((140, 60), (152, 61))):
        line(c, p0, p1, BLUE, 1)
    yield "pool_with_sparks", flat(c)
    c = blank(W, H); layered(c, ellipse_mask(W, H, 80, 62, 6, 5), 2, 2)
    line(c, (100, 40), (130, 25), BLUE, 3)  # a fat spark bigger than the pool
    yield "fat_spark_bigger_than_pool", flat(c)

    # --- input formats (same content, different PNG colour types) --------
    c = blank(W, H); layered(c, ellipse_mask(W, H, 80, 60, 25, 18, 15), 3, 4)
    rgb = colourise(c, rng, "fg")
    yield "format_rgba", np.dstack([rgb, rng.integers(0, 256, (H, W), dtype=np.int64).astype(np.uint8)])
    g = np.where(c == BLUE, 230, np.where(c > 0, 150, 20)).astype(np.uint8)
    yield "format_gray", g  # gray 230 -> blue, 150 -> black


# --------------------------------------------------------------------------
# the exact-60 set (centroid (80, 60))
# --------------------------------------------------------------------------

def exact60_frames(rng):
    W, H = 160, 120
    W2, H2 = 320, 240
    def fr(w, h, *rects):
        c = blank(w, h)
        for r in rects:
            layered(c, rect_mask(w, h, *r), 0, 0)
        return colourise(c, rng, "flat")
    yield "exact60_right_in", fr(W, H, (140, 50, 148, 70))        # 60.0
    yield "exact61_right_out", fr(W, H, (141, 50, 148, 70))       # 61.0
    yield "exact60_left_in", fr(W, H, (10, 50, 20, 70))           # 60.0
    yield "exact61_left_out", fr(W, H, (10, 50, 19, 70))          # 61.0
    yield "exact60_bottom_in_320x240", fr(W2, H2, (70, 120, 90, 130))
    yield "exact61_bottom_out_320x240", fr(W2, H2, (70, 121, 90, 130))
    yield "exact60_diagonal_corner_in_320x240", fr(W2, H2, (116, 108, 130, 120))  # (36,48)
    yield "dist60.6_diagonal_corner_out_320x240", fr(W2, H2, (117, 108, 130, 120))
    yield "exact60_small_in_vs_big_61_out_320x240", fr(W2, H2, (140, 55, 145, 66), (171, 0, 200, 30), (0, 0, 19, 100))


# --------------------------------------------------------------------------

def write(outdir, name, img, written):
    path = os.path.join(outdir, name + ".png")
    if img.ndim == 3 and img.shape[2] == 3:
        out = img[..., ::-1]
    elif img.ndim == 3 and img.shape[2] == 4:
        out = img[..., [2, 1, 0, 3]]
    else:
        out = img
    assert name not in written, name
    ok = cv2.imwrite(path, np.ascontiguousarray(out), [cv2.IMWRITE_PNG_COMPRESSION, 9])
    assert ok, path
    written.append(name)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--count", type=int, default=80, help="number of random frames")
    ap.add_argument("--any-size", action="store_true",
                    help="random sizes anywhere in 160x120..640x480 (default: 160x120, 320x240, 640x480)")
    ap.add_argument("--no-special", action="store_true", help="skip the hand-designed cases")
    ap.add_argument("--clean", action="store_true", help="delete OUTDIR/*.png first")
    ap.add_argument("--exact60", action="store_true",
                    help="write only the integer-centroid (80, 60) distance-boundary set")
    args = ap.parse_args(argv)

    os.makedirs(args.outdir, exist_ok=True)
    if args.clean:
        for f in os.listdir(args.outdir):
            if f.endswith(".png"):
                os.remove(os.path.join(args.outdir, f))
    rng = np.random.default_rng(args.seed)
    written = []

    if args.exact60:
        for name, img in exact60_frames(rng):
            write(args.outdir, name, img, written)
        print(f"wrote {len(written)} frames to {args.outdir}", file=sys.stderr)
        return 0

    if not args.no_special:
        for name, img in special_frames(rng):
            write(args.outdir, name, img, written)

    kinds = KINDS + EXTRA_KINDS
    for i in range(args.count):
        if args.any_size:
            if rng.random() < 0.3:
                w, h = [(160, 120), (320, 240), (640, 480)][int(rng.integers(0, 3))]
            else:
                w = int(rng.integers(160, 641))
                h = int(rng.integers(120, 481))
        else:
            u = rng.random()
            w, h = (160, 120) if u < 0.55 else (320, 240) if u < 0.92 else (640, 480)
        kind = kinds[i % len(kinds)] if i < len(kinds) else str(rng.choice(kinds))
        cls = random_frame(rng, w, h, kind)
        # noise only on a subset (noise costs PNG bytes)
        u = rng.random()
        if w * h <= 160 * 120 * 1.5:
            mode = "flat" if u < 0.5 else "fg" if u < 0.8 else "full" if u < 0.92 else "tight"
            bg_max = int(rng.integers(4, 41))
        else:
            mode = "flat" if u < 0.6 else "fg"
            bg_max = 0
        rgb = colourise(cls, rng, mode, bg_max=bg_max)
        check_classes(rgb, cls)
        write(args.outdir, f"rand_{i:03d}_{kind}_{mode}_{w}x{h}", rgb, written)

    print(f"wrote {len(written)} frames to {args.outdir}", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
