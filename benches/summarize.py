#!/usr/bin/env python3
"""Prints the criterion medians of `cargo bench --bench vision` as a Markdown table
(bench x frame size), read from target/criterion/*/*/new/estimates.json.

    python3 benches/summarize.py [CRITERION_DIR] [--baseline NAME]
"""
import json
import os
import sys


def fmt(ns):
    return f"{ns / 1e6:.3f} ms" if ns >= 1e6 else f"{ns / 1e3:.1f} µs"


def main():
    args = sys.argv[1:]
    baseline = "new"
    if "--baseline" in args:
        i = args.index("--baseline")
        baseline = args[i + 1]
        del args[i:i + 2]
    root = args[0] if args else "target/criterion"
    rows, sizes = {}, []
    for dirpath, _, files in os.walk(root):
        if "estimates.json" not in files or os.path.basename(dirpath) != baseline:
            continue
        with open(os.path.join(dirpath, "benchmark.json")) as f:
            meta = json.load(f)
        with open(os.path.join(dirpath, "estimates.json")) as f:
            median = json.load(f)["median"]["point_estimate"]
        name = f"{meta['group_id']}/{meta['function_id']}"
        size = meta["value_str"]
        rows.setdefault(name, {})[size] = median
        if size not in sizes:
            sizes.append(size)
    sizes.sort(key=lambda s: [int(v) for v in s.split("x")])
    print("| bench | " + " | ".join(sizes) + " |")
    print("|---|" + "---:|" * len(sizes))
    for name in sorted(rows):
        cells = [fmt(rows[name][s]) if s in rows[name] else "" for s in sizes]
        print(f"| {name} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
