#!/usr/bin/env python3
"""Independent OpenCV reference implementation of the oxycut vision pipeline.

Usage:
    python3 testdata/opencv_reference.py --thresholds R,G,B --centroid X,Y \
        --baseline I [--sigma S | --sigma-x SX --sigma-y SY] [--max-distance D] \
        [--weights R,G,B] [--saturation S] [--lambda L] FRAME...

Prints CSV to stdout with the header

    frame,pool,contour_area,hull_area,convexity,raw_intensity,intensity,state

one row per readable frame.  See testdata/README.md for the exact semantics.
Unreadable frames are reported on stderr (no row is printed for them) and make
the exit status non-zero once every frame has been processed.
"""

import argparse
import os
import sys

import cv2
import numpy as np

try:  # keep OpenCV's own decoder warnings off stderr; we report errors ourselves
    cv2.utils.logging.setLogLevel(cv2.utils.logging.LOG_LEVEL_ERROR)
except AttributeError:
    pass

HEADER = "frame,pool,contour_area,hull_area,convexity,raw_intensity,intensity,state"

# Pixel classes (precedence blue > green > red > black).
BLACK, RED, GREEN, BLUE = 0, 1, 2, 3


def parse_triple(text, cast, what):
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"{what} needs three comma-separated values, got {text!r}")
    try:
        return tuple(cast(p) for p in parts)
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"bad {what} {text!r}: {e}")


def parse_pair(text):
    parts = text.split(",")
    if len(parts) != 2:
        raise argparse.ArgumentTypeError(f"centroid needs X,Y, got {text!r}")
    try:
        return float(parts[0]), float(parts[1])
    except ValueError as e:
        raise argparse.ArgumentTypeError(f"bad centroid {text!r}: {e}")


def fmt(x):
    return repr(float(x))


def load_rgb(path):
    """Read an 8-bit PNG (RGB, RGBA or gray) and return (R, G, B) uint8 planes.

    Returns None when the file cannot be read or is not 8-bit.
    """
    if not os.path.isfile(path):
        return None, "no such file"
    raw = cv2.imread(path, cv2.IMREAD_UNCHANGED)
    if raw is None:
        return None, "cannot read image"
    if raw.dtype != np.uint8:
        return None, f"unsupported sample type {raw.dtype} (only 8-bit images are supported)"
    bgr = cv2.imread(path, cv2.IMREAD_COLOR)  # gray -> replicated, alpha dropped
    if bgr is None or bgr.ndim != 3 or bgr.shape[2] != 3:
        return None, "cannot decode image as colour"
    b, g, r = cv2.split(bgr)
    return (r, g, b), None


def segment(rgb, thresholds):
    """Class map (uint8, 0..3) from strict per-channel thresholds."""
    r, g, b = rgb
    on = []
    for plane, cut in zip((r, g, b), thresholds):
        # THRESH_BINARY: dst = maxval if src > thresh else 0 (strict).
        _, m = cv2.threshold(plane, cut, 1, cv2.THRESH_BINARY)
        on.append(m.astype(bool))
    r_on, g_on, b_on = on
    cls = np.zeros(r.shape, np.uint8)
    cls[r_on] = RED
    cls[g_on] = GREEN
    cls[b_on] = BLUE  # later assignments win -> precedence blue > green > red
    return cls


def find_pool(cls, centroid, max_distance):
    """Return (area, hull_area) of the pool contour, or None."""
    mask = (cls == BLUE).astype(np.uint8)
    padded = cv2.copyMakeBorder(mask, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
    contours, _ = cv2.findContours(padded, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    best = None  # (key, area, hull_area)
    pt = (float(centroid[0]), float(centroid[1]))
    for c in contours:
        c = (c - 1).astype(np.int32)
        area = cv2.contourArea(c)
        hull_area = cv2.contourArea(cv2.convexHull(c))
        if hull_area == 0:
            continue
        res = cv2.pointPolygonTest(c, pt, True)
        d = 0.0 if res >= 0 else -res
        if not d <= max_distance:
            continue
        first = c[0, 0]
        # largest area, then smaller distance, then first point smallest (y, x)
        key = (-area, d, int(first[1]), int(first[0]))
        if best is None or key < best[0]:
            best = (key, area, hull_area)
    if best is None:
        return None
    return best[1], best[2]


def raw_intensity(cls, centroid, sigma, weights, sigma_y=None):
    """Sum of g * w over the frame; sigma is sigma_x, and sigma_y defaults to it."""
    if sigma_y is None:
        sigma_y = sigma
    h, w = cls.shape
    xc, yc = centroid
    x = np.arange(w, dtype=np.float64)[None, :]
    y = np.arange(h, dtype=np.float64)[:, None]
    two_sx2 = 2.0 * sigma * sigma
    two_sy2 = 2.0 * sigma_y * sigma_y
    g = np.exp(-((x - xc) ** 2) / two_sx2 - ((y - yc) ** 2) / two_sy2)
    wmap = np.zeros(cls.shape, np.float64)
    wmap[cls == RED] = weights[0]
    wmap[cls == GREEN] = weights[1]
    wmap[cls == BLUE] = weights[2]
    return float(np.sum(g * wmap, dtype=np.float64))


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--thresholds", default="200,200,200",
                    type=lambda s: parse_triple(s, int, "thresholds"))
    ap.add_argument("--centroid", required=True, type=parse_pair)
    ap.add_argument("--baseline", required=True, type=float)
    ap.add_argument("--sigma", default=30.0, type=float,
                    help="sigma_x and sigma_y (default 30)")
    ap.add_argument("--sigma-x", default=None, type=float, help="sigma_x (default: --sigma)")
    ap.add_argument("--sigma-y", default=None, type=float, help="sigma_y (default: --sigma)")
    ap.add_argument("--max-distance", default=60.0, type=float)
    ap.add_argument("--weights", default="0.01,0.04,0.16",
                    type=lambda s: parse_triple(s, float, "weights"))
    ap.add_argument("--saturation", default=10.0, type=float)
    ap.add_argument("--lambda", dest="lam", default=0.5, type=float)
    ap.add_argument("frames", nargs="+", metavar="FRAME")
    args = ap.parse_args(argv)

    if not args.baseline > 0:
        ap.error("--baseline must be > 0")
    sigma_x = args.sigma if args.sigma_x is None else args.sigma_x
    sigma_y = args.sigma if args.sigma_y is None else args.sigma_y
    if not (sigma_x > 0 and sigma_y > 0):
        ap.error("--sigma, --sigma-x and --sigma-y must be > 0")
    if not args.saturation > 0:
        ap.error("--saturation must be > 0")

    failures = 0
    out = sys.stdout
    out.write(HEADER + "\n")
    for path in args.frames:
        rgb, err = load_rgb(path)
        if rgb is None:
            print(f"error: {path}: {err}", file=sys.stderr)
            failures += 1
            continue
        cls = segment(rgb, args.thresholds)
        pool = find_pool(cls, args.centroid, args.max_distance)
        raw = raw_intensity(cls, args.centroid, sigma_x, args.weights, sigma_y)
        norm = raw / args.baseline
        inten = min(args.saturation, norm) / args.saturation
        if pool is None:
            c = 0.0
            fields = [path, "0", "", "", ""]
        else:
            area, hull_area = pool
            c = area / hull_area
            fields = [path, "1", fmt(area), fmt(hull_area), fmt(c)]
        state = args.lam * c + (1.0 - args.lam) * inten
        fields += [fmt(raw), fmt(inten), fmt(state)]
        out.write(",".join(fields) + "\n")
    out.flush()
    if failures:
        print(f"error: {failures} frame(s) could not be read", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
