#!/usr/bin/env bash
# Times dancing bars again from a plan against dancing the whole song, each
# as a fresh process, in one run: `dance2gltf SONG --plan PLAN --again BARS`
# (bars 17-20 by default) next to `dance2gltf SONG`, on the 207 s DANCE_C_4
# of the dataset unless a song is given; then the plan danced as it is.
#
#   bash benches/again.sh [SONG.mp3 [BARS]]
#
# Each command is run $BENCH_RUNS times (default 5), the fastest counts.
# DANCE2GLTF_BIN times an already built binary instead of building one.
set -euo pipefail
cd "$(dirname "$0")/.."
source benches/lib.sh
data="${DANCE2GLTF_DATA:-../shared/dataset}"
song="${1:-$data/DANCE_C_4/audio.mp3}"
bars="${2:-17-20}"
[ -f "$song" ] || { echo "no song at $song (set DANCE2GLTF_DATA or pass a song)" >&2; exit 1; }
bench_binary
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
export BENCH_RUNS="${BENCH_RUNS:-5}"

"$bin" "$song" -o "$work/whole.glb" --plan-out "$work/plan.json" --force --quiet
whole=$(best_of "$bin" "$song" -o "$work/whole.glb" --force --quiet)
again=$(best_of "$bin" "$song" --plan "$work/plan.json" --again "$bars" -o "$work/again.glb" --force --quiet)
plan=$(best_of "$bin" "$song" --plan "$work/plan.json" -o "$work/plan.glb" --force --quiet)
row() {
    local s kib
    read -r s kib <<<"$2"
    printf "%-44s %6.2f s, peak %4d MiB\n" "$1" "$s" $((kib / 1024))
}
echo "song: $song"
row "dance2gltf SONG (the whole dance):" "$whole"
row "  --plan PLAN --again $bars:" "$again"
row "  --plan PLAN (as it is):" "$plan"
awk -v a="${again%% *}" -v w="${whole%% *}" 'BEGIN{printf "again / whole: %.2f\n", a / w}'
