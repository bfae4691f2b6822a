#!/usr/bin/env bash
# The per-frame pipeline (`analyze --bench`, one thread) against the OpenCV peer
# (`benches/opencv_peer.py`, one thread) on the same synthetic frames, in the same run.
#
#   bash benches/compare_opencv.sh            # 640x480, 1280x720, 1920x1080
#   SIZES="640x480 1920x1080" ROUNDS=20 REPEATS=3 bash benches/compare_opencv.sh
#
# Frames come from `oxycut synth` (8 pools per size, the flame frame calibrates).
# Each side prints the median over ROUNDS rounds of its cost per frame; with REPEATS > 1 the two
# sides alternate and the table shows the median of the repeats. Needs python3 with numpy and
# opencv-python-headless.
set -euo pipefail
cd "$(dirname "$0")/.."

SIZES=${SIZES:-"640x480 1280x720 1920x1080"}
ROUNDS=${ROUNDS:-20}
REPEATS=${REPEATS:-3}
WORK=$(mktemp -d)
trap 'rm -rf "$WORK"' EXIT

cargo build --release --quiet -p oxycut-cli
OXYCUT=${CARGO_TARGET_DIR:-target}/release/oxycut

median() { sort -n | awk '{ v[NR] = $1 } END { print (NR % 2) ? v[(NR + 1) / 2] : (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }

declare -A OURS THEIRS
for size in $SIZES; do
    dir="$WORK/$size"
    "$OXYCUT" synth --out "$dir" --size "$size"
    : > "$WORK/ours_$size"
    : > "$WORK/theirs_$size"
    for _ in $(seq "$REPEATS"); do
        "$OXYCUT" analyze --calibrate-from "$dir/flame.png" --bench "$ROUNDS" -- "$dir"/pool_*.png \
            2>&1 >/dev/null | sed -n 's/^bench: \([0-9]*\) ns.*/\1/p' >> "$WORK/ours_$size"
        # OpenBLAS's core-type overrides slow numpy down on some processors: unset them here only.
        env -u OPENBLAS_CORETYPE -u OPENBLAS_L2_SIZE \
            python3 benches/opencv_peer.py --calibrate-from "$dir/flame.png" --rounds "$ROUNDS" \
            "$dir"/pool_*.png | sed -n 's/^opencv: \([0-9]*\) ns.*/\1/p' >> "$WORK/theirs_$size"
    done
    OURS[$size]=$(median < "$WORK/ours_$size")
    THEIRS[$size]=$(median < "$WORK/theirs_$size")
done

echo
echo "| frame size | oxycut \`analyze --bench\` | OpenCV peer | speedup |"
echo "|---|---:|---:|---:|"
for size in $SIZES; do
    awk -v s="$size" -v o="${OURS[$size]}" -v t="${THEIRS[$size]}" \
        'BEGIN { printf "| %s | %.1f µs | %.1f µs | %.1f× |\n", s, o / 1e3, t / 1e3, t / o }'
done
first=${SIZES%% *}
last=${SIZES##* }
awk -v a="$first" -v b="$last" -v o1="${OURS[$first]}" -v o2="${OURS[$last]}" \
    'BEGIN { printf "\noxycut cost at %s / cost at %s: %.2f\n", b, a, o2 / o1 }'
echo "($REPEATS repeats x $ROUNDS rounds x 8 frames per size; $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
