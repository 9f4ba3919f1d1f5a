# Shared by the bench scripts: `source benches/lib.sh`.

# best_of CMD...: prints "seconds peak_kib" of the fastest of $BENCH_RUNS
# (default 3) runs of CMD, each a fresh process timed by /usr/bin/time. On a
# busy machine more runs make the fastest steadier.
best_of() {
    local best="" line
    for _ in $(seq "${BENCH_RUNS:-3}"); do
        line=$(/usr/bin/time -f "%e %M" "$@" 2>&1 >/dev/null | tail -n 1)
        if [ -z "$best" ] || awk -v a="${line%% *}" -v b="${best%% *}" 'BEGIN{exit !(a<b)}'; then best=$line; fi
    done
    echo "$best"
}

# bench_inputs [SONG]: sets $song (default: DANCE_C_4 of the dataset) and
# $python (a Python with librosa), or stops with a message saying what is
# missing.
bench_inputs() {
    local data="${DANCE2GLTF_DATA:-../shared/dataset}"
    song="${1:-$data/DANCE_C_4/audio.mp3}"
    python="${DANCE2GLTF_PYTHON:-${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}/venv/bin/python}"
    [ -f "$song" ] || { echo "no song at $song (set DANCE2GLTF_DATA or pass a song)" >&2; exit 1; }
    "$python" -c "import librosa" || { echo "$python has no librosa: run tests/run.sh first" >&2; exit 1; }
}

# bench_binary: sets $bin to $DANCE2GLTF_BIN, or builds the release binary
# and sets it to that.
bench_binary() {
    if [ -n "${DANCE2GLTF_BIN:-}" ]; then
        bin="$DANCE2GLTF_BIN"
    else
        cargo build --release --quiet
        bin="${CARGO_TARGET_DIR:-target}/release/dance2gltf"
    fi
}
