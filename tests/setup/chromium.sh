#!/usr/bin/env bash
# Installs what the browser tests drive, once: Debian's Chromium (when
# /usr/bin/chromium is missing, with apt-get) and the npm package
# playwright-core, pinned, into the tools folder. Idempotent: a second run
# with both present does nothing. Prints the lines to export for the tests.
#
#   DANCE2GLTF_TOOLS  tools folder (default: $HOME/.cache/dance2gltf)
#   CHROMIUM          the browser to use (default: /usr/bin/chromium)
#
# playwright-core never downloads a browser of its own: the tests start
# this Chromium through it (tests/browser/harness.mjs).
set -euo pipefail
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
dir="$tools/browser"
version="1.66.1"
chromium="${CHROMIUM:-/usr/bin/chromium}"
command -v node >/dev/null || { echo "chromium.sh: node is not installed (apt-get install nodejs npm)" >&2; exit 1; }
command -v npm >/dev/null || { echo "chromium.sh: npm is not installed (apt-get install npm)" >&2; exit 1; }
if [ ! -x "$chromium" ]; then
    if [ "$chromium" != /usr/bin/chromium ]; then
        echo "chromium.sh: $chromium is not an executable" >&2
        exit 1
    fi
    sudo=""
    [ "$(id -u)" -eq 0 ] || sudo="sudo"
    echo "chromium.sh: installing Debian's chromium" >&2
    $sudo apt-get update -qq >&2
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium >&2
fi
if [ -f "$dir/node_modules/playwright-core/package.json" ] &&
   grep -q "\"version\": \"$version\"" "$dir/node_modules/playwright-core/package.json"; then
    echo "playwright-core $version already in $dir" >&2
else
    mkdir -p "$dir"
    PLAYWRIGHT_SKIP_BROWSER_DOWNLOAD=1 npm install --silent --no-audit --no-fund \
        --prefix "$dir" "playwright-core@$version" >&2
fi
echo "export DANCE2GLTF_CHROMIUM=$chromium"
echo "export DANCE2GLTF_PLAYWRIGHT_DIR=$dir"
