#!/usr/bin/env python3
"""Deterministic synthetic footage of a whole cut, for the `replay` example.

Usage:
    python3 testdata/make_replay_frames.py OUTDIR [--seed S] [--size WxH] [--clean]

Writes 8-bit RGB PNGs OUTDIR/frame_00000.png, frame_00001.png, ... (150 by
default) in four stages:

    frames   0..19   flame only: a small blue ellipse (about 7x11 px, every
                     channel > 200) at a fixed point near the centre, its
                     position jittered by at most 1 px, with a dim blue-ish
                     halo (every channel <= 200, some values exactly 200, so
                     black for the segmentation), a few 1-3 px blue sparks
                     far away, over dark noise (every channel < 60)
    frames  20..49   a pool growing around the flame (blue core, green band,
                     red band, as in make_frames.py), with sparks
    frames  50..149  blocks of 10 frames alternating between hot pools
                     (large, convex, bright: state >= 0.75) and cold pools
                     (small, dented, ragged or crescent-shaped: 0.25 <=
                     state <= 0.55, a pool always present), with sparks

Colours come from make_frames.colourise (modes "full" and, on some frames,
"tight", whose values hug the 200 cutoff) and are checked with
make_frames.check_classes, so thresholds 200,200,200 recover the drawn
class map exactly.

The generator calibrates itself from frames 0..19 the way the session does
(largest 8-connected blue blob per frame, mean of the centroids, mean raw
intensity at that centroid) and evaluates every later frame with
opencv_reference.py. A hot or cold frame whose state falls outside its band
is redrawn (from the same RNG stream, so the output is still deterministic),
and it asserts that every frame from 20 on has a pool with state >= 0.25, so
a replay with --calibration-frames 20 and up to 30 preheat frames never trips
the supervisor's pool-lost abort (no pool or state < 0.2 for more than 1 s).

Everything is drawn with numpy.random.default_rng(seed) (default seed 1):
the same seed and size give byte-identical PNGs. A summary (per-frame stage,
pool and state, the calibration) is printed to stderr.
"""

import argparse
import importlib.util
import math
import os
import sys

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))


def _load(name):
    spec = importlib.util.spec_from_file_location(name, os.path.join(HERE, name + ".py"))
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


ref = _load("opencv_reference")
mf = _load("make_frames")

BLACK, RED, GREEN, BLUE = mf.BLACK, mf.RED, mf.GREEN, mf.BLUE
THRESHOLDS = (200, 200, 200)
SIGMA, MAX_DIST, WEIGHTS, SAT, LAM = 30.0, 60.0, (0.01, 0.04, 0.16), 10.0, 0.5

N_FLAME, N_GROW, N_ALT, BLOCK = 20, 30, 100, 10
HOT_MIN, COLD_MIN, COLD_MAX = 0.75, 0.25, 0.55


# --------------------------------------------------------------------------
# drawing
# --------------------------------------------------------------------------

def flame_mask(w, h, fx, fy):
    """The torch flame: an ellipse with semi-axes 3 x 5 (7 x 11 px)."""
    return mf.ellipse_mask(w, h, fx, fy, 3, 5)


def jitter(rng):
    return int(rng.integers(-1, 2)), int(rng.integers(-1, 2))


def tiny_sparks(cls, rng, cx, cy, n):
    """1-3 px blue sparks more than 40 px from the flame (smaller than the flame)."""
    h, w = cls.shape
    for _ in range(n):
        ang = rng.uniform(0, 2 * np.pi)
        d = rng.uniform(40, 110)
        x0, y0 = cx + d * math.cos(ang), cy + d * math.sin(ang)
        ln = int(rng.integers(0, 3))
        a2 = ang + rng.normal(0, 0.3)
        x1, y1 = x0 + ln * math.cos(a2), y0 + ln * math.sin(a2)
        mf.line(cls, (x0, y0), (x1, y1), BLUE, 1)


def halo(rgb, cls, fx, fy, rng):
    """A dim blue-ish glow around the flame on black pixels only: every channel <= 200
    (B exactly 200 on the inner ring), so it stays black for the segmentation."""
    h, w = cls.shape
    inner = cv2.dilate(flame_mask(w, h, fx, fy), mf.kernel(2)).astype(bool)
    outer = cv2.dilate(flame_mask(w, h, fx, fy), mf.kernel(5)).astype(bool)
    free = cls == BLACK
    ring_in = inner & free
    ring_out = outer & ~inner & free
    n = int(ring_in.sum())
    rgb[ring_in] = np.stack([rng.integers(120, 201, n), rng.integers(150, 201, n),
                             np.full(n, 200)], axis=1).astype(np.uint8)
    n = int(ring_out.sum())
    rgb[ring_out] = np.stack([rng.integers(30, 100, n), rng.integers(60, 140, n),
                              rng.integers(120, 200, n)], axis=1).astype(np.uint8)


def noise_mode(rng):
    return "tight" if rng.random() < 0.15 else "full"


def grow_frame(rng, w, h, fx, fy, k):
    """Frame k (0-based) of the growth stage: core radius from 3 to 20 px, growing slowly
    at first (cubically), so the state crosses s* = 0.6 a few frames into control."""
    u = (k + 1) / N_GROW
    r = 3.0 + 17.0 * u ** 3
    cls = mf.blank(w, h)
    core = mf.ellipse_mask(w, h, fx, fy, r * 1.05, r * 0.9, 10.0 * u)
    jx, jy = jitter(rng)
    core |= flame_mask(w, h, fx + jx, fy + jy)
    gw, rw = int(round(1 + 3 * u)), int(round(1 + 5 * u))
    mf.layered(cls, core, gw, rw)
    mf.add_sparks(cls, rng, fx, fy, int(rng.integers(0, 5)), dmin=30, dmax=140)
    return cls


def hot_frame(rng, w, h, fx, fy):
    cls = mf.blank(w, h)
    r = float(rng.uniform(11, 26))
    cx, cy = fx + rng.normal(0, 1.5), fy + rng.normal(0, 1.5)
    core = mf.ellipse_mask(w, h, cx, cy, r, r * rng.uniform(0.75, 1.0), rng.uniform(0, 180))
    jx, jy = jitter(rng)
    core |= flame_mask(w, h, fx + jx, fy + jy)
    mf.layered(cls, core, int(rng.integers(2, 6)), int(rng.integers(3, 8)))
    mf.add_sparks(cls, rng, fx, fy, int(rng.integers(1, 8)), dmin=r + 8, dmax=150)
    return cls


def cold_core(rng, w, h, fx, fy):
    kind = str(rng.choice(["lobed", "dented", "ragged", "crescent"]))
    r = float(rng.uniform(7, 14))
    cx, cy = fx + rng.normal(0, 1.5), fy + rng.normal(0, 1.5)
    if kind == "lobed":  # a star with deep lobes
        k = int(rng.integers(3, 7))
        a = rng.uniform(0.35, 0.6)
        ph = rng.uniform(0, 2 * np.pi)
        fn = lambda t: r * (1 + a * np.sin(k * t + ph)) / (1 + a) * 1.3
        return kind, mf.poly_mask(w, h, mf.radial_pts(cx, cy, fn, n=90))
    if kind == "dented":  # an ellipse with rectangular notches cut in
        m = mf.ellipse_mask(w, h, cx, cy, r * 1.2, r, rng.uniform(0, 180))
        for _ in range(int(rng.integers(2, 5))):
            ang = rng.uniform(0, 2 * np.pi)
            d = r * rng.uniform(0.3, 0.8)
            nx, ny = cx + d * math.cos(ang), cy + d * math.sin(ang)
            s = int(rng.integers(2, 5))
            x0, y0 = int(round(nx)) - s, int(round(ny)) - s
            m[mf.rect_mask(w, h, x0, y0, x0 + 2 * s, y0 + 2 * s).astype(bool)] = 0
            # open the notch to the outside along the same direction
            ox, oy = cx + 1.6 * r * math.cos(ang), cy + 1.6 * r * math.sin(ang)
            cut = mf.blank(w, h)
            mf.line(cut, (nx, ny), (ox, oy), 1, 2 * s)
            m[cut.astype(bool)] = 0
        return kind, m
    if kind == "ragged":  # a union of small discs
        m = mf.blank(w, h)
        for _ in range(int(rng.integers(4, 9))):
            ang = rng.uniform(0, 2 * np.pi)
            d = r * rng.uniform(0, 0.9)
            m |= mf.disc_mask(w, h, cx + d * math.cos(ang), cy + d * math.sin(ang),
                              rng.uniform(2.5, 0.55 * r + 2.5))
        return kind, m
    # crescent: a disc with an offset disc removed; its hollow may hold the flame
    m = mf.disc_mask(w, h, cx, cy, r * 1.3)
    ang = rng.uniform(0, 2 * np.pi)
    off = r * rng.uniform(0.5, 0.9)
    m[mf.disc_mask(w, h, cx + off * math.cos(ang), cy + off * math.sin(ang), r * 1.1).astype(bool)] = 0
    return kind, m


def cold_frame(rng, w, h, fx, fy):
    cls = mf.blank(w, h)
    kind, core = cold_core(rng, w, h, fx, fy)
    gw, rw = int(rng.integers(0, 3)), int(rng.integers(1, 5))
    mf.layered(cls, core, gw, rw)
    jx, jy = jitter(rng)
    mf.layered(cls, flame_mask(w, h, fx + jx, fy + jy), 0, 0)  # the flame itself
    mf.add_sparks(cls, rng, fx, fy, int(rng.integers(1, 8)), dmin=30, dmax=150)
    return kind, cls


# --------------------------------------------------------------------------
# evaluation with the reference (for the bands and the summary only)
# --------------------------------------------------------------------------

def classes_of(rgb):
    return ref.segment((rgb[..., 0], rgb[..., 1], rgb[..., 2]), THRESHOLDS)


def blob_centroid(rgb):
    mask = (rgb[..., 2] > THRESHOLDS[2]).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(mask, connectivity=8)
    assert n > 1, "calibration frame without flame"
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    ys, xs = np.nonzero(labels == best)
    return xs.sum() / xs.size, ys.sum() / ys.size


def calibrate(frames):
    cents = [blob_centroid(f) for f in frames]
    cx = sum(c[0] for c in cents) / len(cents)
    cy = sum(c[1] for c in cents) / len(cents)
    base = sum(ref.raw_intensity(classes_of(f), (cx, cy), SIGMA, WEIGHTS) for f in frames) / len(frames)
    return (cx, cy), base


def evaluate(rgb, centroid, baseline):
    cls = classes_of(rgb)
    pool = ref.find_pool(cls, centroid, MAX_DIST)
    raw = ref.raw_intensity(cls, centroid, SIGMA, WEIGHTS)
    inten = min(SAT, raw / baseline) / SAT
    c = 0.0 if pool is None else pool[0] / pool[1]
    return pool is not None, c, inten, LAM * c + (1 - LAM) * inten


def colour(cls, rng):
    rgb = mf.colourise(cls, rng, noise_mode(rng), bg_max=59)
    mf.check_classes(rgb, cls)
    return rgb


# --------------------------------------------------------------------------

def parse_size(text):
    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise argparse.ArgumentTypeError(f"size must be WxH, got {text!r}")
    if w < 160 or h < 120:
        raise argparse.ArgumentTypeError("size must be at least 160x120")
    return w, h


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("outdir")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--size", type=parse_size, default=(320, 240), metavar="WxH")
    ap.add_argument("--clean", action="store_true", help="delete OUTDIR/frame_*.png first")
    args = ap.parse_args(argv)
    w, h = args.size
    rng = np.random.default_rng(args.seed)
    os.makedirs(args.outdir, exist_ok=True)
    if args.clean:
        for f in os.listdir(args.outdir):
            if f.startswith("frame_") and f.endswith(".png"):
                os.remove(os.path.join(args.outdir, f))
    fx, fy = w // 2, h // 2  # the flame's nominal position
    frames, notes = [], []

    for _ in range(N_FLAME):
        cls = mf.blank(w, h)
        jx, jy = jitter(rng)
        mf.layered(cls, flame_mask(w, h, fx + jx, fy + jy), 0, 0)
        tiny_sparks(cls, rng, fx, fy, int(rng.integers(0, 3)))
        rgb = mf.colourise(cls, rng, "full", bg_max=59)
        halo(rgb, cls, fx + jx, fy + jy, rng)
        mf.check_classes(rgb, cls)
        frames.append(rgb)
        notes.append("flame")
    centroid, baseline = calibrate(frames)

    for k in range(N_GROW):
        cls = grow_frame(rng, w, h, fx, fy, k)
        rgb = colour(cls, rng)
        if k < 3:
            halo(rgb, cls, fx, fy, rng)
            mf.check_classes(rgb, cls)
        frames.append(rgb)
        notes.append("grow")

    redraws = 0
    for k in range(N_ALT):
        hot = (k // BLOCK) % 2 == 0
        for attempt in range(200):
            if hot:
                kind, cls = "hot", hot_frame(rng, w, h, fx, fy)
            else:
                kind, cls = cold_frame(rng, w, h, fx, fy)
                kind = "cold-" + kind
            rgb = colour(cls, rng)
            found, c, i, s = evaluate(rgb, centroid, baseline)
            if found and ((hot and s >= HOT_MIN) or (not hot and COLD_MIN <= s <= COLD_MAX)):
                break
            redraws += 1
        else:
            raise SystemExit(f"could not draw a {'hot' if hot else 'cold'} frame in 200 attempts")
        frames.append(rgb)
        notes.append(kind)

    print(f"calibration centroid ({centroid[0]!r}, {centroid[1]!r}), baseline {baseline!r}", file=sys.stderr)
    lo = 1.0
    for n, (rgb, note) in enumerate(zip(frames, notes)):
        path = os.path.join(args.outdir, f"frame_{n:05d}.png")
        ok = cv2.imwrite(path, np.ascontiguousarray(rgb[..., ::-1]), [cv2.IMWRITE_PNG_COMPRESSION, 9])
        assert ok, path
        if n >= N_FLAME:
            found, c, i, s = evaluate(rgb, centroid, baseline)
            assert found and s >= COLD_MIN, f"frame {n}: pool {found}, state {s}"
            lo = min(lo, s)
            print(f"frame {n:3d} {note:14s} pool {int(found)} c {c:.4f} i {i:.4f} s {s:.4f}", file=sys.stderr)
    print(f"wrote {len(frames)} frames ({w}x{h}) to {args.outdir}; lowest state from frame {N_FLAME}: "
          f"{lo:.4f}; {redraws} redraws", file=sys.stderr)
    return 0


if __name__ == "__main__":
    sys.exit(main())
