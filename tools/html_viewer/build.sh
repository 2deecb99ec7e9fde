#!/usr/bin/env bash
# Regenerates dist/viewer.min.js, the three.js viewer that voxroad's html export embeds in every
# page (cmake/export_target.cmake turns the committed bundle into a C++ string at configure
# time). Needs node and npm; fetches the exact versions of package-lock.json from the npm
# registry. Commit the regenerated dist/viewer.min.js.
set -euo pipefail
cd "$(dirname "$0")"
npm ci --no-audit --no-fund
npx --no-install esbuild src/viewer.js --bundle --minify --format=iife --target=es2020 \
  --charset=ascii --legal-comments=eof --outfile=dist/viewer.min.js
echo "build.sh: wrote $(pwd)/dist/viewer.min.js ($(wc -c <dist/viewer.min.js) bytes)"
