#!/usr/bin/env python3
"""Times the paper's per-frame vision pipeline (Akl et al. §5) built from OpenCV kernels, on one
thread: the peer that `analyze --bench` is compared with (see BENCHMARKS.md).

    python3 benches/opencv_peer.py [--calibrate-from FLAME | --centroid X,Y] [--rounds N] FRAME...

Per frame, as `FrameAnalyzer::analyze_into` does (decoding is not timed, as in `analyze --bench`):

1. classes: `cv2.split`, `cv2.threshold(THRESH_BINARY)` per channel to the class values
   1 (red), 2 (green), 3 (blue), `cv2.max` of the three (precedence blue > green > red);
2. pool: `cv2.findContours(RETR_EXTERNAL, CHAIN_APPROX_NONE)` on the zero-padded blue mask,
   `contourArea`, `convexHull` + `contourArea`, `pointPolygonTest(measureDist=True)` per
   contour, the largest |K| within the max distance (ties: nearer, then first);
3. intensity: `cv2.LUT` (class -> weight, float64) and the separable Gaussian as two BLAS
   matrix-vector products, `gy @ (W @ gx)`, with the 1-D tables cached per size.

Prints `opencv: <median> ns/frame (<frames> frames, <N> rounds)`; `--csv FILE` also writes the
features per frame in the `analyze` CSV format (convexity and raw intensity), for a sanity check.
"""

import os

# One thread for every kernel: set before numpy / OpenCV load their thread pools.
for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[var] = "1"

import argparse  # noqa: E402
import statistics  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402

import cv2  # noqa: E402
import numpy as np  # noqa: E402

cv2.setNumThreads(1)


def parse_pair(text):
    x, y = text.split(",")
    return float(x), float(y)


def parse_triple(text, cast):
    a, b, c = text.split(",")
    return cast(a), cast(b), cast(c)


def load_rgb(path):
    bgr = cv2.imread(path, cv2.IMREAD_COLOR)
    if bgr is None:
        raise SystemExit(f"error: {path}: cannot read image")
    return np.ascontiguousarray(bgr[:, :, ::-1])  # interleaved RGB8, like the Rust input


def flame_centroid(path, blue_cut):
    """Paper §4 on one frame: the mean pixel of the largest 8-connected blue blob."""
    rgb = load_rgb(path)
    _, mask = cv2.threshold(rgb[:, :, 2], blue_cut, 1, cv2.THRESH_BINARY)
    n, labels, stats, centroids = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n < 2:
        raise SystemExit(f"error: {path}: no flame")
    best = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    return float(centroids[best][0]), float(centroids[best][1])


class Pipeline:
    def __init__(self, thresholds, centroid, sigma, weights, max_distance):
        self.thresholds = thresholds
        self.centroid = centroid
        self.sigma = sigma
        self.max_distance = max_distance
        lut = np.zeros(256, np.float64)
        lut[1], lut[2], lut[3] = weights
        self.lut = lut.reshape(1, 256)
        self.tables = {}

    def gaussian(self, w, h):
        key = (w, h)
        if key not in self.tables:
            xc, yc = self.centroid
            two_s2 = 2.0 * self.sigma * self.sigma
            gx = np.exp(-((np.arange(w, dtype=np.float64) - xc) ** 2) / two_s2)
            gy = np.exp(-((np.arange(h, dtype=np.float64) - yc) ** 2) / two_s2)
            self.tables[key] = (gx, gy)
        return self.tables[key]

    def run(self, rgb):
        tr, tg, tb = self.thresholds
        r, g, b = cv2.split(rgb)
        _, r1 = cv2.threshold(r, tr, 1, cv2.THRESH_BINARY)
        _, g2 = cv2.threshold(g, tg, 2, cv2.THRESH_BINARY)
        _, b3 = cv2.threshold(b, tb, 3, cv2.THRESH_BINARY)
        cls = cv2.max(cv2.max(r1, g2), b3)

        padded = cv2.copyMakeBorder(b3, 1, 1, 1, 1, cv2.BORDER_CONSTANT, value=0)
        contours, _ = cv2.findContours(
            padded, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE, offset=(-1, -1)
        )
        best = None
        pt = (float(self.centroid[0]), float(self.centroid[1]))
        for c in contours:
            hull_area = cv2.contourArea(cv2.convexHull(c))
            if hull_area == 0:
                continue
            res = cv2.pointPolygonTest(c, pt, True)
            d = 0.0 if res >= 0 else -res
            if not d <= self.max_distance:
                continue
            area = cv2.contourArea(c)
            first = c[0, 0]
            key = (-area, d, int(first[1]), int(first[0]))
            if best is None or key < best[0]:
                best = (key, area, hull_area)

        h, w = cls.shape
        gx, gy = self.gaussian(w, h)
        weights = cv2.LUT(cls, self.lut)
        raw = float(gy @ (weights @ gx))
        if best is None:
            return None, raw
        return best[1] / best[2], raw


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--calibrate-from", metavar="FLAME")
    ap.add_argument("--centroid", type=parse_pair)
    ap.add_argument("--thresholds", default=(200, 200, 200), type=lambda s: parse_triple(s, int))
    ap.add_argument("--weights", default=(0.01, 0.04, 0.16), type=lambda s: parse_triple(s, float))
    ap.add_argument("--sigma", default=30.0, type=float)
    ap.add_argument("--max-distance", default=60.0, type=float)
    ap.add_argument("--rounds", default=20, type=int)
    ap.add_argument("--csv", metavar="FILE")
    ap.add_argument("frames", nargs="+", metavar="FRAME")
    args = ap.parse_args()

    if args.centroid is not None:
        centroid = args.centroid
    elif args.calibrate_from is not None:
        centroid = flame_centroid(args.calibrate_from, args.thresholds[2])
    else:
        ap.error("give --centroid X,Y or --calibrate-from FLAME")

    pipeline = Pipeline(args.thresholds, centroid, args.sigma, args.weights, args.max_distance)
    frames = [load_rgb(p) for p in args.frames]
    results = [pipeline.run(f) for f in frames]  # warm-up (tables, caches)
    if args.csv:
        with open(args.csv, "w") as out:
            out.write("frame,convexity,raw_intensity\n")
            for path, (c, raw) in zip(args.frames, results):
                out.write(f"{path},{'' if c is None else repr(c)},{raw!r}\n")

    per_frame = []
    for _ in range(args.rounds):
        start = time.perf_counter_ns()
        for f in frames:
            pipeline.run(f)
        per_frame.append((time.perf_counter_ns() - start) / len(frames))
    median = statistics.median(per_frame)
    print(f"opencv: {median:.0f} ns/frame ({len(frames)} frames, {args.rounds} rounds)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
