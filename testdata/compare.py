#!/usr/bin/env python3
"""Compare an `analyze` CSV with an OpenCV reference CSV (same header, rows matched by frame).

    python3 testdata/compare.py EXPECTED.csv GOT.csv

Tolerances (issue "vision core", Done when): same pool found or not, areas within 1e-6,
convexity within 1e-9 relative, raw intensity within 1e-6 relative or 1e-5 absolute,
`intensity` and `state` within 1e-6. Prints the worst deviations and exits non-zero on a mismatch.
"""
import csv
import sys


def load(path):
    with open(path, newline="") as f:
        return {row["frame"]: row for row in csv.DictReader(f)}


def main():
    expected, got = load(sys.argv[1]), load(sys.argv[2])
    failures, worst = [], {"area": 0.0, "convexity_rel": 0.0, "raw_rel": 0.0, "intensity": 0.0, "state": 0.0}
    missing = sorted(set(expected) - set(got))
    failures += [f"{f}: missing from {sys.argv[2]}" for f in missing]
    for frame, e in expected.items():
        g = got.get(frame)
        if g is None:
            continue
        if e["pool"] != g["pool"]:
            failures.append(f"{frame}: pool {e['pool']} vs {g['pool']}")
            continue
        if e["pool"] == "1":
            for k in ("contour_area", "hull_area"):
                d = abs(float(e[k]) - float(g[k]))
                worst["area"] = max(worst["area"], d)
                if d > 1e-6:
                    failures.append(f"{frame}: {k} {e[k]} vs {g[k]}")
            ce, cg = float(e["convexity"]), float(g["convexity"])
            rel = abs(ce - cg) / max(abs(ce), 1e-300)
            worst["convexity_rel"] = max(worst["convexity_rel"], rel)
            if rel > 1e-9:
                failures.append(f"{frame}: convexity {ce} vs {cg}")
        re_, rg = float(e["raw_intensity"]), float(g["raw_intensity"])
        rel = abs(re_ - rg) / max(abs(re_), 1e-300)
        worst["raw_rel"] = max(worst["raw_rel"], rel if re_ else 0.0)
        if abs(re_ - rg) > 1e-5 and rel > 1e-6:
            failures.append(f"{frame}: raw_intensity {re_} vs {rg}")
        for k in ("intensity", "state"):
            d = abs(float(e[k]) - float(g[k]))
            worst[k] = max(worst[k], d)
            if d > 1e-6:
                failures.append(f"{frame}: {k} {e[k]} vs {g[k]}")
    print(f"{len(expected)} frames compared; worst deviations: " + ", ".join(f"{k} {v:.3g}" for k, v in worst.items()))
    for f in failures:
        print("MISMATCH", f)
    print(f"{len(expected) - len(failures)} passed, {len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
