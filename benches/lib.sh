# Shared by the bench scripts: `source benches/lib.sh`.

# best_of CMD...: prints "seconds peak_kib" of the fastest of 3 runs of CMD,
# each a fresh process timed by /usr/bin/time.
best_of() {
    local best="" line
    for _ in 1 2 3; do
        line=$(/usr/bin/time -f "%e %M" "$@" 2>&1 >/dev/null | tail -n 1)
        if [ -z "$best" ] || awk -v a="${line%% *}" -v b="${best%% *}" 'BEGIN{exit !(a<b)}'; then best=$line; fi
    done
    echo "$best"
}
