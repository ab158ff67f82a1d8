#!/usr/bin/env bash
# Installs what the viewer check needs, through the package registries only, then runs it
# in both viewers:
#   bash viewer/check/run.sh RECORD.mcap LAYOUT.json SCREENSHOT.png
# Foxglove Studio 1.48.0 writes SCREENSHOT.png, Lichtblick 1.28.1 SCREENSHOT-lichtblick.png.
# Chromium comes from Debian; Foxglove Studio 1.48.0, React 17, puppeteer-core and the
# MCAP reader come from npm at the exact versions of package-lock.json. Lichtblick is not
# on any registry: its web build is read from $LICHTBLICK, by default
# ../shared/viewers/lichtblick-1.28.1 beside the clone; without it that half is skipped.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ $# -eq 3 ] || { echo "usage: $0 RECORD.mcap LAYOUT.json SCREENSHOT.png" >&2; exit 2; }
[ -f "$1" ] || { echo "viewer-check: $1: no such record; run make fig3 first" >&2; exit 2; }
[ -f "$2" ] || { echo "viewer-check: $2: no such layout" >&2; exit 2; }
if ! command -v "${CHROMIUM:-/usr/bin/chromium}" > /dev/null; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium > /dev/null
fi
# Reinstalled whenever package-lock.json differs from the one installed last.
if ! cmp -s "$here/package-lock.json" "$here/node_modules/.stickslip-installed-lock"; then
  (cd "$here" && npm ci --no-audit --no-fund --loglevel=error)
  cp "$here/package-lock.json" "$here/node_modules/.stickslip-installed-lock"
fi
mkdir -p "$(dirname "$3")"
status=0
node "$here/check.mjs" foxglove "$1" "$2" "$3" || status=1
lichtblick="${LICHTBLICK:-$here/../../../shared/viewers/lichtblick-1.28.1}"
if [ -f "$lichtblick/index.html" ]; then
  LICHTBLICK="$lichtblick" node "$here/check.mjs" lichtblick "$1" "$2" "${3%.png}-lichtblick.png" || status=1
else
  echo "viewer-check: no Lichtblick web build at $lichtblick (set LICHTBLICK=DIR); the Lichtblick half is skipped"
fi
exit $status
