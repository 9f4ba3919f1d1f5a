#!/usr/bin/env bash
# Times `dance2gltf features` against librosa on the same song, each as a
# fresh process, in one run; then the peak memory of a 60-minute song.
#
#   bash benches/features.sh [SONG.mp3]
#
# SONG defaults to DANCE_C_4 of the dataset (207 s). Needs the venv that
# tests/run.sh installs (or DANCE2GLTF_PYTHON pointing at a Python with
# librosa 0.11). Each side runs 3 times (BENCH_RUNS=N: N times); the fastest
# run counts.
set -euo pipefail
cd "$(dirname "$0")/.."
source benches/lib.sh
bench_inputs "$@"

cargo build --release --quiet
target="${CARGO_TARGET_DIR:-target}"
bin="$target/release/dance2gltf"
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT


echo "song: $song"
ours=$(best_of "$bin" features "$song" -o "$work/features.npy")
theirs=$(best_of "$python" benches/librosa_features.py "$song")
read -r ours_s ours_kib <<<"$ours"
read -r theirs_s theirs_kib <<<"$theirs"
printf "dance2gltf features: %6.2f s, peak %5d MiB\n" "$ours_s" $((ours_kib / 1024))
printf "librosa:             %6.2f s, peak %5d MiB\n" "$theirs_s" $((theirs_kib / 1024))
awk -v a="$theirs_s" -v b="$ours_s" 'BEGIN{printf "speed-up: %.1fx\n", a/b}'

"$bin" demo-song --seconds 3600 --channels 2 -o "$work/hour.wav" >/dev/null
hour=$(best_of "$bin" features "$work/hour.wav" -o "$work/hour.npy")
read -r hour_s hour_kib <<<"$hour"
printf "60-minute song:      %6.2f s, peak %5d MiB\n" "$hour_s" $((hour_kib / 1024))
