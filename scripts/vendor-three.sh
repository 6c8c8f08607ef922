#!/usr/bin/env bash
# Vendors three.js for `meshfilter studio` (run by hand when upgrading; its
# output is committed, so neither builds nor the page need npm or a
# network): three's npm package and its OrbitControls, bundled into one ES
# module with comments stripped (esbuild), and its licence.
#   scripts/vendor-three.sh [VERSION]   (default 0.187.0)
set -euo pipefail
cd "$(dirname "$0")/.."
version=${1:-0.187.0}
out=crates/meshfilter-cli/studio
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
(
    cd "$tmp"
    npm init -y >/dev/null
    npm install --silent --no-audit --no-fund "three@$version" esbuild@0.25 >/dev/null
    cat > entry.js <<'JS'
export * from 'three';
export { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
JS
    npx --no-install esbuild entry.js --bundle --format=esm --minify --legal-comments=none \
        --log-level=warning --outfile=three.js
)
{
    echo "/* three.js $version (https://threejs.org), MIT licence: see /LICENSE-three.txt. */"
    cat "$tmp/three.js"
} > "$out/three.js"
# The banner's own URL is a comment; the page fetches nothing from it.
sed -i '1s|(https://threejs.org)|(threejs.org)|' "$out/three.js"
cp "$tmp/node_modules/three/LICENSE" "$out/LICENSE-three.txt"
echo "vendored three.js $version into $out"
