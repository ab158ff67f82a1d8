#!/usr/bin/env bash
# Installs what the viewer check needs, through the package registries only, then runs it:
#   bash viewer/check/run.sh RECORD.mcap LAYOUT.json SCREENSHOT.png
# Chromium comes from Debian; Foxglove Studio 1.48.0, React 17, puppeteer-core and the
# MCAP reader come from npm at the exact versions of package-lock.json.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
[ $# -eq 3 ] || { echo "usage: $0 RECORD.mcap LAYOUT.json SCREENSHOT.png" >&2; exit 2; }
[ -f "$1" ] || { echo "viewer-check: $1: no such record; run make fig3 first" >&2; exit 2; }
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
exec node "$here/check.mjs" "$1" "$2" "$3"
