#!/usr/bin/env bash
# The viewer check's npm packages (Foxglove Studio 1.48.0, React 17, puppeteer-core, the
# MCAP reader) at the exact versions of package-lock.json, installed whenever that file
# differs from the one installed last. run.sh calls it; CI calls it early, in the background.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if ! cmp -s "$here/package-lock.json" "$here/node_modules/.stickslip-installed-lock"; then
  (cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$here/package-lock.json" "$here/node_modules/.stickslip-installed-lock"
fi
