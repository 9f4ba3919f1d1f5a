#!/usr/bin/env bash
# Songs per minute of `dance2gltf batch --jobs 2` against one
# `dance2gltf SONG` process per song, on the same 12 songs, in one run: the
# processes one after another (a shell loop) and two at a time
# (xargs -P 2). Each way is timed 3 times, wall clock from the first song to
# the last file, the three ways in turn; the fastest of each counts, and the
# CPU time of that run is printed beside it. The batch's dances are checked
# to be the processes' byte for byte.
#
#   bash benches/batch.sh
#
# The songs are the first 12 of the dataset ($DANCE2GLTF_DATA, default
# ../shared/dataset), 2.5 to 4 minutes each, of every style.
# DANCE2GLTF_BIN times an already built binary instead of building one.
set -euo pipefail
cd "$(dirname "$0")/.."
source benches/lib.sh

data="${DANCE2GLTF_DATA:-../shared/dataset}"
bench_binary
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

# The songs, as NAME.mp3 in one folder (every dataset song is audio.mp3).
mkdir "$work/songs"
for dir in $(find "$data" -mindepth 1 -maxdepth 1 -type d -name 'DANCE_*' | sort | head -n 12); do
    [ -f "$dir/audio.mp3" ] && ln -s "$(realpath "$dir/audio.mp3")" "$work/songs/$(basename "$dir").mp3"
done
songs=("$work"/songs/*.mp3)
[ "${#songs[@]}" -eq 12 ] || { echo "need 12 songs in $data, found ${#songs[@]} (set DANCE2GLTF_DATA)" >&2; exit 1; }

# best "WALL CPU"...: the one with the smallest wall time.
best() { printf "%s\n" "$@" | sort -g | head -n 1; }
# timed CMD...: "WALL CPU": the seconds CMD took, and the CPU seconds it and
# its processes used (user and system).
timed() {
    local TIMEFORMAT="%R %U %S" t
    t=$({ time "$@" >/dev/null; } 2>&1)
    awk -v t="$t" 'BEGIN{split(t, x, " "); printf "%.3f %.3f", x[1], x[2] + x[3]}'
}
one() { "$bin" "$1" -o "$work/single/$(basename "${1%.mp3}").glb" --force --quiet; }
loop() { for s in "${songs[@]}"; do one "$s"; done; }
pairs() { printf "%s\0" "${songs[@]}" | xargs -0 -n 1 -P 2 "$bin_one"; }
batch() { "$bin" batch "$work/songs" -o "$work/batch" --jobs 2 --force --quiet; }

# xargs runs a command, not a shell function: a script that dances one song.
bin_one="$work/one.sh"
printf '#!/bin/sh\nexec "%s" "$1" -o "%s/single/$(basename "$1" .mp3).glb" --force --quiet\n' "$bin" "$work" >"$bin_one"
chmod +x "$bin_one"
mkdir -p "$work/single"

declare -a t_loop t_pairs t_batch
for _ in 1 2 3; do
    t_loop+=("$(timed loop)")
    t_pairs+=("$(timed pairs)")
    t_batch+=("$(timed batch)")
done
for s in "${songs[@]}"; do
    name=$(basename "${s%.mp3}")
    cmp -s "$work/batch/$name.glb" "$work/single/$name.glb" ||
        { echo "$name: the batch's dance differs from the process's" >&2; exit 1; }
done

# The music's length, from the batch's summary (duration, the 6th column).
minutes=$(awk -F, 'NR > 1 {t += $6} END {printf "%.1f", t / 60}' "$work/batch/summary.csv")
echo "12 songs, $minutes minutes of music, on $(nproc) cores"
# row LABEL "WALL CPU"
row() {
    awk -v l="$1" -v t="$2" 'BEGIN{split(t, x, " ");
        printf "%-36s %6.2f s  %5.1f songs a minute  (CPU %5.2f s)\n", l, x[1], 12 * 60 / x[1], x[2]}'
}
loop_t=$(best "${t_loop[@]}")
pairs_t=$(best "${t_pairs[@]}")
batch_t=$(best "${t_batch[@]}")
row "dance2gltf SONG, one after another:" "$loop_t"
row "dance2gltf SONG, two at a time:" "$pairs_t"
row "dance2gltf batch --jobs 2:" "$batch_t"
awk -v a="${loop_t%% *}" -v b="${pairs_t%% *}" -v c="${batch_t%% *}" \
    'BEGIN{printf "batch --jobs 2: %.2fx the songs a minute of one process after another, %.2fx of two at a time\n", a / c, b / c}'
