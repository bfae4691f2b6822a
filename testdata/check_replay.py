#!/usr/bin/env python3
"""Independent check of the `replay` example's telemetry against OpenCV.

Usage:
    python3 testdata/check_replay.py --frames DIR --fps F --calibration-frames N \
        --preheat-frames M --telemetry OUT.csv [--thresholds R,G,B]

Frames are the PNGs (and the other extensions `replay` reads) of DIR sorted by
file name, frame k at t = k / F, as `replay --fps F` does.

1. Calibration (paper §4), with OpenCV: for each of the first N frames the
   blue mask (B > cutoff, strict), cv2.connectedComponentsWithStats(mask,
   connectivity=8), the largest component by pixel count (ties to the one
   whose first pixel comes first in raster order, which is the lowest label),
   its centroid = mean of its pixel coordinates (x = column, y = row). The
   flame centroid is the mean of the N centroids; the baseline is the mean over
   the N frames of the raw intensity at that centroid (sigma 30, weights
   0.01/0.04/0.16, full-frame Gaussian sum, opencv_reference.raw_intensity).
2. Features: every conditioning and control row is compared with
   opencv_reference.py's features of its frame (calibrated centroid and
   baseline, the thresholds, sigma 30, max distance 60, saturation 10, lambda
   0.5): `pool` 1/0 exactly, `convexity` (empty without a pool) within 1e-9
   relative, `intensity` and `state` within 1e-6. Calibration rows must have
   empty feature columns.
3. Rows and phases: one row per frame in order with t = k / F (within 1e-12),
   plus at most one final stop row (phase finished or aborted, the last
   frame's t, velocity 0, the last frame's position and features). Phases never
   go back in the order calibration, conditioning, control, finished/aborted;
   exactly N calibration rows, then M conditioning rows, control from frame
   N+M. state_ref is 0.6 on every row.
4. The control law (paper §6 C) on every control row k, with row k-1:
   dt = t_k - t_(k-1), e = 0.6 - s_k (s* = 0.5*0.95 + 0.5*0.25),
   a_k = clamp(-2.0 e, -0.008, 0.008) (the `acceleration` column),
   v_k = clamp(v_(k-1) + a_k dt, 0, 0.02) (the `velocity` column, v = 0 before
   the first control row), position_k = position_(k-1) + v_(k-1) dt, all
   within 1e-9. On every row 0 <= v <= 0.02 and |a| <= 0.008; outside control
   the acceleration is empty and the velocity 0; the last row has velocity 0.

Prints the calibration, a summary (rows checked, worst deviation per
quantity), up to 40 failure messages, and the closing line
`N passed, M failed` (checks). Exit status 0 when nothing failed, 1 otherwise,
2 for unusable arguments or files.
"""

import argparse
import csv
import importlib.util
import math
import os
import sys

import cv2
import numpy as np

HERE = os.path.dirname(os.path.abspath(__file__))
_spec = importlib.util.spec_from_file_location("opencv_reference", os.path.join(HERE, "opencv_reference.py"))
ref = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(ref)

SIGMA, MAX_DIST, WEIGHTS, SATURATION, LAMBDA = 30.0, 60.0, (0.01, 0.04, 0.16), 10.0, 0.5
GAIN, V_MAX, A_MAX = 2.0, 0.02, 0.008
S_REF = 0.5 * 0.95 + 0.5 * 0.25  # s* = lambda c* + (1 - lambda) i* = 0.6
FRAME_EXTENSIONS = ("png", "jpg", "jpeg", "bmp", "tif", "tiff", "pnm", "ppm")
HEADER = ["t", "phase", "position", "velocity", "acceleration", "convexity", "intensity", "state",
          "state_ref", "pool"]
PHASE_ORDER = {"calibration": 0, "conditioning": 1, "control": 2, "finished": 3, "aborted": 3}

TOL_T = 1e-12
TOL_CONVEXITY_REL = 1e-9
TOL_FEATURE = 1e-6
TOL_LAW = 1e-9


class Checks:
    def __init__(self):
        self.passed = 0
        self.failed = 0
        self.messages = []
        self.worst = {}  # quantity -> (deviation, where)

    def ok(self, cond, msg):
        if cond:
            self.passed += 1
        else:
            self.failed += 1
            self.messages.append(msg)
        return cond

    def close(self, quantity, got, want, tol, where, rel=False):
        """|got - want| <= tol (relative to |want| when rel); records the worst deviation."""
        dev = abs(got - want)
        if rel:
            dev = dev / abs(want) if want != 0 else (0.0 if got == 0 else math.inf)
        if math.isnan(dev):
            dev = math.inf
        if quantity not in self.worst or dev > self.worst[quantity][0]:
            self.worst[quantity] = (dev, where)
        return self.ok(dev <= tol, f"{where}: {quantity} {got!r}, expected {want!r} "
                                   f"({'rel ' if rel else ''}deviation {dev:.3g} > {tol:g})")


def parse_thresholds(text):
    parts = text.split(",")
    if len(parts) != 3:
        raise argparse.ArgumentTypeError(f"expected R,G,B, got {text!r}")
    try:
        vals = tuple(int(p) for p in parts)
    except ValueError:
        raise argparse.ArgumentTypeError(f"bad thresholds {text!r}")
    if not all(0 <= v <= 255 for v in vals):
        raise argparse.ArgumentTypeError(f"cutoffs must be in 0..255, got {text!r}")
    return vals


def frame_files(d):
    names = [n for n in os.listdir(d)
             if n.rsplit(".", 1)[-1].lower() in FRAME_EXTENSIONS and "." in n
             and os.path.isfile(os.path.join(d, n))]
    # `replay` sorts by file name (bytes on Unix); str order equals UTF-8 byte order.
    names.sort(key=lambda n: os.fsencode(n))
    return [os.path.join(d, n) for n in names]


def load(path):
    rgb, err = ref.load_rgb(path)
    if rgb is None:
        raise SystemExit(f"error: {path}: {err}")
    return rgb


def largest_blob_centroid(rgb, blue_cutoff):
    """Centroid of the largest 8-connected blue blob (ties: first in raster order), or None."""
    _, _, b = rgb
    mask = (b > blue_cutoff).astype(np.uint8)
    n, labels, stats, cents = cv2.connectedComponentsWithStats(mask, connectivity=8)
    if n <= 1:
        return None
    areas = stats[1:, cv2.CC_STAT_AREA]
    biggest = np.flatnonzero(areas == areas.max()) + 1
    if len(biggest) > 1:  # first in raster order: smallest flat index of a pixel
        flat = labels.ravel()
        first = {int(l): int(np.flatnonzero(flat == l)[0]) for l in biggest}
        label = min(biggest, key=lambda l: first[int(l)])
    else:
        label = int(biggest[0])
    ys, xs = np.nonzero(labels == label)
    cx, cy = int(xs.sum()) / xs.size, int(ys.sum()) / ys.size  # exact integer sums
    # OpenCV's own centroid must agree (it sums the same integers in double)
    assert abs(cents[label][0] - cx) <= 1e-9 and abs(cents[label][1] - cy) <= 1e-9
    return cx, cy


def calibrate(paths, thresholds):
    cents = []
    for p in paths:
        c = largest_blob_centroid(load(p), thresholds[2])
        if c is None:
            raise SystemExit(f"error: calibration frame {p} shows no blue blob")
        cents.append(c)
    sx = sy = 0.0
    for cx, cy in cents:  # sequential sums, as the crate does
        sx += cx
        sy += cy
    centroid = (sx / len(cents), sy / len(cents))
    total = 0.0
    for p in paths:
        cls = ref.segment(load(p), thresholds)
        total += ref.raw_intensity(cls, centroid, SIGMA, WEIGHTS)
    spread = max(math.hypot(cx - centroid[0], cy - centroid[1]) for cx, cy in cents)
    return centroid, total / len(paths), spread


def features(path, thresholds, centroid, baseline):
    cls = ref.segment(load(path), thresholds)
    pool = ref.find_pool(cls, centroid, MAX_DIST)
    raw = ref.raw_intensity(cls, centroid, SIGMA, WEIGHTS)
    inten = min(SATURATION, raw / baseline) / SATURATION
    c = None if pool is None else pool[0] / pool[1]
    state = LAMBDA * (0.0 if c is None else c) + (1.0 - LAMBDA) * inten
    return c, inten, state


def fnum(row, key):
    """A float column; None when empty."""
    v = row[key]
    return None if v == "" else float(v)


def clamp(x, lo, hi):
    return min(max(x, lo), hi)


def check_features(chk, row, where, expected):
    c_ref, i_ref, s_ref = expected
    chk.ok(row["pool"] == ("1" if c_ref is not None else "0"),
           f"{where}: pool {row['pool']!r}, OpenCV {'1' if c_ref is not None else '0'}")
    conv = fnum(row, "convexity")
    if c_ref is None:
        chk.ok(conv is None, f"{where}: convexity {row['convexity']!r} without a pool")
    elif chk.ok(conv is not None, f"{where}: convexity empty, OpenCV {c_ref!r}"):
        chk.close("convexity (rel)", conv, c_ref, TOL_CONVEXITY_REL, where, rel=True)
    for key, want in (("intensity", i_ref), ("state", s_ref)):
        got = fnum(row, key)
        if chk.ok(got is not None, f"{where}: {key} empty"):
            chk.close(key, got, want, TOL_FEATURE, where)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--frames", required=True, metavar="DIR")
    ap.add_argument("--fps", required=True, type=float, metavar="F")
    ap.add_argument("--calibration-frames", required=True, type=int, metavar="N")
    ap.add_argument("--preheat-frames", required=True, type=int, metavar="M")
    ap.add_argument("--telemetry", required=True, metavar="OUT.csv")
    ap.add_argument("--thresholds", default=(200, 200, 200), type=parse_thresholds, metavar="R,G,B")
    args = ap.parse_args(argv)
    if not (math.isfinite(args.fps) and args.fps > 0):
        ap.error("--fps must be finite and > 0")
    if args.calibration_frames < 1 or args.preheat_frames < 0:
        ap.error("need --calibration-frames >= 1 and --preheat-frames >= 0")
    N, M, fps, thr = args.calibration_frames, args.preheat_frames, args.fps, args.thresholds

    paths = frame_files(args.frames)
    if len(paths) < N:
        print(f"error: {args.frames}: {len(paths)} frames, fewer than N = {N}", file=sys.stderr)
        return 2
    try:
        with open(args.telemetry, newline="") as f:
            reader = csv.reader(f)
            header = next(reader, None)
            rows = [dict(zip(HEADER, r)) for r in reader]
    except OSError as e:
        print(f"error: {args.telemetry}: {e}", file=sys.stderr)
        return 2

    chk = Checks()
    chk.ok(header == HEADER, f"header {header!r}, expected {HEADER!r}")
    with open(args.telemetry, newline="") as f:
        widths = [len(r) for r in csv.reader(f)][1:]
    bad_width = [i for i, w in enumerate(widths) if w != len(HEADER)]
    if not chk.ok(not bad_width, f"rows {bad_width[:5]} do not have {len(HEADER)} fields"):
        for i in bad_width:
            rows[i] = {k: rows[i].get(k, "") for k in HEADER}

    # --- calibration --------------------------------------------------------------------
    centroid, baseline, spread = calibrate(paths[:N], thr)
    print(f"calibration (OpenCV): centroid ({centroid[0]!r}, {centroid[1]!r}), baseline {baseline!r}, "
          f"spread {spread:.4f} px")

    # --- rows and phases ----------------------------------------------------------------
    F = len(paths)
    n_rows = len(rows)
    why = ""
    if n_rows < F and rows and rows[-1]["phase"] in ("finished", "aborted"):
        why = f"; the session stopped ({rows[-1]['phase']}) on frame {n_rows - 1} and read no further frames"
    chk.ok(n_rows in (F, F + 1), f"{n_rows} telemetry rows for {F} frames (expected {F} or {F + 1}){why}")
    frame_rows = rows[:F]
    stop_row = rows[F] if n_rows == F + 1 else None
    phases = [r["phase"] for r in rows]
    unknown = sorted({p for p in phases if p not in PHASE_ORDER})
    chk.ok(not unknown, f"unknown phases {unknown}")
    order = [PHASE_ORDER.get(p, -1) for p in phases]
    back = [i for i in range(1, len(order)) if order[i] < order[i - 1]]
    chk.ok(not back, f"phase goes back at rows {back[:5]}")
    stopped = [i for i in range(len(order) - 1) if order[i] == 3]
    chk.ok(not stopped, f"rows after the session stopped: {stopped[:5]} (only the last row may be "
                        f"finished/aborted)")
    n_cal = phases.count("calibration")
    n_cond = phases.count("conditioning")
    chk.ok(n_cal == N, f"{n_cal} calibration rows, expected {N}")
    chk.ok(n_cond == M, f"{n_cond} conditioning rows, expected {M}")
    for k, r in enumerate(frame_rows):
        want = "calibration" if k < N else "conditioning" if k < N + M else "control"
        if want == "control" and k == len(frame_rows) - 1 and r["phase"] in ("finished", "aborted") \
                and stop_row is None:
            continue  # the session stopped on the last frame itself (no extra stop row)
        chk.ok(r["phase"] == want, f"row {k} (frame {os.path.basename(paths[k])}): phase "
                                   f"{r['phase']!r}, expected {want!r}")
    for k, r in enumerate(rows):
        kk = min(k, F - 1)
        chk.close("t", float(r["t"]), kk / fps, TOL_T, f"row {k}")
        chk.close("state_ref", float(r["state_ref"]), S_REF, 1e-12, f"row {k}")
    if stop_row is not None:
        chk.ok(stop_row["phase"] in ("finished", "aborted"),
               f"row {F} (stop row): phase {stop_row['phase']!r}, expected finished or aborted")

    # --- features -----------------------------------------------------------------------
    n_feat = 0
    for k, r in enumerate(frame_rows):
        where = f"row {k} ({r['phase']}, {os.path.basename(paths[k])})"
        if r["phase"] == "calibration":
            empty = [c for c in ("convexity", "intensity", "state", "pool") if r[c] != ""]
            chk.ok(not empty, f"{where}: calibration row has non-empty {', '.join(f'{c}={r[c]!r}' for c in empty)}")
            continue
        check_features(chk, r, where, features(paths[k], thr, centroid, baseline))
        n_feat += 1
    if stop_row is not None and frame_rows:
        last = frame_rows[-1]
        for c in ("convexity", "intensity", "state", "pool", "position"):
            chk.ok(stop_row[c] == last[c], f"stop row: {c} {stop_row[c]!r}, last frame's {last[c]!r}")

    # --- the control law ----------------------------------------------------------------
    n_law = 0
    first_control = True
    for k, r in enumerate(rows):
        where = f"row {k} ({r['phase']})"
        v = fnum(r, "velocity")
        a = fnum(r, "acceleration")
        pos = fnum(r, "position")
        if not chk.ok(v is not None and pos is not None, f"{where}: velocity or position empty"):
            continue
        chk.ok(0.0 <= v <= V_MAX, f"{where}: velocity {v!r} outside [0, {V_MAX}]")
        if a is not None:
            chk.ok(abs(a) <= A_MAX, f"{where}: |acceleration| {a!r} > {A_MAX}")
        if r["phase"] != "control":
            chk.ok(a is None, f"{where}: acceleration {r['acceleration']!r} outside control")
            chk.ok(v == 0.0, f"{where}: velocity {v!r} outside control")
            if r["phase"] in ("calibration", "conditioning"):
                chk.ok(pos == 0.0, f"{where}: position {pos!r} before control")
            continue
        n_law += 1
        if not chk.ok(k > 0, f"{where}: control on the first row"):
            continue
        p = rows[k - 1]
        v_prev = 0.0 if first_control else (fnum(p, "velocity") or 0.0)
        if first_control:
            chk.ok(fnum(p, "velocity") == 0.0, f"{where}: velocity {p['velocity']!r} before control")
        first_control = False
        dt = float(r["t"]) - float(p["t"])
        s = fnum(r, "state")
        if not chk.ok(s is not None and a is not None, f"{where}: state or acceleration empty"):
            continue
        e = S_REF - s
        a_want = clamp(-GAIN * e, -A_MAX, A_MAX)
        v_want = clamp(v_prev + a_want * dt, 0.0, V_MAX)
        pos_want = fnum(p, "position") + v_prev * dt
        chk.close("acceleration", a, a_want, TOL_LAW, where)
        chk.close("velocity", v, v_want, TOL_LAW, where)
        chk.close("position", pos, pos_want, TOL_LAW, where)
    if rows:
        chk.ok(float(rows[-1]["velocity"]) == 0.0, f"last row: velocity {rows[-1]['velocity']!r}, expected 0")

    # --- summary ------------------------------------------------------------------------
    ctl = [r for r in rows if r["phase"] == "control"]
    acc = [float(r["acceleration"]) for r in ctl if r["acceleration"] != ""]
    vel = [float(r["velocity"]) for r in rows]
    print(f"rows: {n_rows} for {F} frames ({n_cal} calibration, {n_cond} conditioning, {len(ctl)} control"
          f"{', stop row ' + stop_row['phase'] if stop_row else ', no stop row'})")
    print(f"checked: {n_feat} rows against OpenCV features, {n_law} control rows against the law")
    if acc:
        sat = sum(abs(x) == A_MAX for x in acc)
        print(f"control: acceleration saturated on {sat}/{len(acc)} rows, velocity in "
              f"[{min(vel)!r}, {max(vel)!r}], at 0 on {sum(float(r['velocity']) == 0 for r in ctl)} "
              f"control rows, at v_max on {sum(float(r['velocity']) == V_MAX for r in ctl)}; "
              f"final position {rows[-1]['position']}")
    print("worst deviations:")
    for q in ("t", "state_ref", "convexity (rel)", "intensity", "state", "acceleration", "velocity", "position"):
        if q in chk.worst:
            dev, where = chk.worst[q]
            print(f"  {q:16s} {dev:.3e}  ({where})")
    for m in chk.messages[:40]:
        print(f"FAIL {m}")
    if len(chk.messages) > 40:
        print(f"... and {len(chk.messages) - 40} more failures")
    print(f"{chk.passed} passed, {chk.failed} failed")
    return 1 if chk.failed else 0


if __name__ == "__main__":
    sys.exit(main())
