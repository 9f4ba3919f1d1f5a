#!/usr/bin/env bash
# Rebuilds the web page's vendored bundle in assets/web/ from the npm
# registry's packages, pinned by assets/web/package.json and checked against
# the SHA-512 digests in assets/web/package-lock.json (npm ci):
#
#   vendor.min.js      three 0.187.0: the parts the page uses (vendor.js),
#                      GLTFLoader and OrbitControls; three-vrm and
#                      three-vrm-animation 3.5.5: the VRM loader plugin and
#                      the VRM Animation loader; one classic script
#                      (esbuild, minified, IIFE) setting the global
#                      `dance2gltfVendor`
#   vendor.min.js.gz   the same, gzipped: what the binary embeds
#   LICENSE-three.txt  three.js's licence
#   LICENSE-three-vrm.txt  three-vrm's licence
#   SHA256SUMS         the three files' SHA-256 digests, which the crate's
#                      tests check the committed files against
#
# The build of dance2gltf embeds the committed bundle and needs no network;
# this script is for updating it.
#
#   bash scripts/web_vendor.sh           rebuild the bundle and licence
#   bash scripts/web_vendor.sh --check   rebuild into a scratch folder and
#                                        fail if the committed files differ
#
#   DANCE2GLTF_TOOLS  tools folder for the npm packages (default:
#                     $HOME/.cache/dance2gltf)
set -euo pipefail
cd "$(dirname "$0")/.."
tools="${DANCE2GLTF_TOOLS:-$HOME/.cache/dance2gltf}"
dir="$tools/web-vendor"
check=false
[ "${1:-}" = "--check" ] && check=true
command -v npm >/dev/null || { echo "web_vendor.sh: npm is not installed (apt-get install npm)" >&2; exit 1; }

mkdir -p "$dir"
cp assets/web/package.json assets/web/package-lock.json "$dir/"
if ! cmp -s assets/web/package-lock.json "$dir/node_modules/.package-lock.json.done" 2>/dev/null; then
    (cd "$dir" && npm ci --ignore-scripts --silent --no-audit --no-fund >&2)
    cp assets/web/package-lock.json "$dir/node_modules/.package-lock.json.done"
fi

out=assets/web
if $check; then
    out="$(mktemp -d)"
    trap 'rm -rf "$out"' EXIT
fi
cp assets/web/vendor.js "$dir/vendor.js"
"$dir/node_modules/.bin/esbuild" "$dir/vendor.js" --bundle --minify --format=iife \
    --global-name=dance2gltfVendor --target=es2020 --legal-comments=none \
    --log-level=warning --outfile="$out/vendor.min.js"
cp "$dir/node_modules/three/LICENSE" "$out/LICENSE-three.txt"
cp "$dir/node_modules/@pixiv/three-vrm/LICENSE" "$out/LICENSE-three-vrm.txt"
(cd "$out" && sha256sum vendor.min.js LICENSE-three.txt LICENSE-three-vrm.txt > SHA256SUMS)
if ! $check; then
    gzip -9 -n -c "$out/vendor.min.js" > "$out/vendor.min.js.gz"
fi

if $check; then
    for f in vendor.min.js LICENSE-three.txt LICENSE-three-vrm.txt SHA256SUMS; do
        if ! cmp -s "$out/$f" "assets/web/$f"; then
            echo "web_vendor.sh: assets/web/$f is not what the pinned packages build" >&2
            exit 1
        fi
    done
    if ! gzip -d -c assets/web/vendor.min.js.gz | cmp -s - assets/web/vendor.min.js; then
        echo "web_vendor.sh: assets/web/vendor.min.js.gz is not vendor.min.js gzipped" >&2
        exit 1
    fi
    echo "assets/web: the bundle is what the pinned packages build" >&2
else
    ls -l assets/web/vendor.min.js >&2
fi
