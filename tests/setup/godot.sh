#!/usr/bin/env bash
# Installs what the game engine test (tests/game_godot.rs) drives, once:
# Debian's godot3 (its editor imports glTF) and xvfb (the editor needs a
# display), with apt-get when missing. Idempotent. Prints the line to export
# for the tests.
#
#   GODOT  the Godot 3 editor to use (default: /usr/bin/godot3)
set -euo pipefail
godot="${GODOT:-/usr/bin/godot3}"
if [ ! -x "$godot" ] || ! command -v xvfb-run >/dev/null; then
    if [ "$godot" != /usr/bin/godot3 ] && [ ! -x "$godot" ]; then
        echo "godot.sh: $godot is not an executable" >&2
        exit 1
    fi
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "godot.sh: installing Debian's godot3 and xvfb" >&2
    $sudo apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq godot3 xvfb xauth >&2
fi
echo "export DANCE2GLTF_GODOT=$godot"
