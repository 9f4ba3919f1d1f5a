#!/usr/bin/env bash
# The web page of a long song (`dance2gltf SONG --html`): its size against
# what the song and the .glb cost as base64 (4/3 of their sizes) plus
# 1.5 MB, and how fast it opens in headless Chromium: the first frame drawn
# and the page ready to play (song decoded, controls on), milliseconds
# after navigation by the page's clock, the fastest and the median of
# BENCH_RUNS (default 5) openings.
#
#   bash benches/page.sh [SONG.mp3]
#
# SONG defaults to DANCE_C_4 of the dataset (207 s). Needs what
# tests/setup/chromium.sh installs (it prints the lines to export).
# DANCE2GLTF_BIN times an already built binary instead of building one.
set -euo pipefail
cd "$(dirname "$0")/.."
source benches/lib.sh
data="${DANCE2GLTF_DATA:-../shared/dataset}"
song="${1:-$data/DANCE_C_4/audio.mp3}"
[ -f "$song" ] || { echo "no song at $song (set DANCE2GLTF_DATA or pass a song)" >&2; exit 1; }
[ -n "${DANCE2GLTF_PLAYWRIGHT_DIR:-}" ] || { echo "run tests/setup/chromium.sh and export what it prints" >&2; exit 1; }

bench_binary
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

"$bin" "$song" -o "$work/page.html" --quiet
"$bin" "$song" -o "$work/page.glb" --quiet
size() { stat -c %s "$1"; }
awk -v page="$(size "$work/page.html")" -v song="$(size "$song")" -v glb="$(size "$work/page.glb")" 'BEGIN {
    bound = 4 / 3 * (song + glb) + 1.5e6
    printf "song %.2f MB, .glb %.2f MB: page %.2f MB, bound %.2f MB (%s)\n",
        song / 1e6, glb / 1e6, page / 1e6, bound / 1e6, page <= bound ? "within" : "OVER"
}'
node benches/page_open.mjs "$work/page.html" "${BENCH_RUNS:-5}"
