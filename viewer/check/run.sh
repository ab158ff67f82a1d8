#!/usr/bin/env bash
# Installs what the viewer check needs, through the package registries only, then runs it
# for each record with its layout, in both viewers at once:
#   bash viewer/check/run.sh RECORD.mcap LAYOUT.json SCREENSHOT.png [RECORD LAYOUT SCREENSHOT ...]
# Foxglove Studio 1.48.0 writes SCREENSHOT.png, Lichtblick 1.28.1 SCREENSHOT-lichtblick.png.
# Chromium comes from Debian; Foxglove Studio 1.48.0, React 17, puppeteer-core and the
# MCAP reader come from npm at the exact versions of package-lock.json. Lichtblick is not
# on any registry: its web build is read from $LICHTBLICK (docs/record.md says how to get
# one); without it that half is skipped.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
if [ $# -eq 0 ] || [ $(($# % 3)) -ne 0 ]; then
  echo "usage: $0 RECORD.mcap LAYOUT.json SCREENSHOT.png [RECORD LAYOUT SCREENSHOT ...]" >&2; exit 2
fi
args=("$@")
for ((i = 0; i < $#; i += 3)); do
  [ -f "${args[i]}" ] || { echo "viewer-check: ${args[i]}: no such record; run its manifest first" >&2; exit 2; }
  [ -f "${args[i+1]}" ] || { echo "viewer-check: ${args[i+1]}: no such layout" >&2; exit 2; }
done
if ! command -v "${CHROMIUM:-/usr/bin/chromium}" > /dev/null; then
  sudo=""; [ "$(id -u)" -eq 0 ] || sudo="sudo"
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq chromium > /dev/null
fi
bash "$here/install.sh"
lichtblick="${LICHTBLICK:-}"
[ -n "$lichtblick" ] && [ -f "$lichtblick/index.html" ] ||
  echo "viewer-check: no Lichtblick web build at $lichtblick (set LICHTBLICK=DIR); the Lichtblick half is skipped"
# The two viewers run side by side, each over the records in turn in one browser: most of a
# check is the viewer parsing the record, one core each. Each viewer's lines are printed
# together once both are done, with its time.
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
check_all() {
  local viewer="$1" suffix="$2" start=$SECONDS status=0 triples=()
  for ((i = 0; i < ${#args[@]}; i += 3)); do
    local shot="${args[i+2]}"
    mkdir -p "$(dirname "$shot")"
    triples+=("${args[i]}" "${args[i+1]}" "${shot%.png}$suffix.png")
  done
  node "$here/check.mjs" "$viewer" "${triples[@]}" || status=1
  echo "viewer-check: $viewer took $((SECONDS - start)) s"
  return $status
}
check_all foxglove "" > "$tmp/foxglove.log" 2>&1 &
foxglove=$!
lichtblick_status=0
if [ -f "$lichtblick/index.html" ]; then
  LICHTBLICK="$lichtblick" check_all lichtblick -lichtblick > "$tmp/lichtblick.log" 2>&1 || lichtblick_status=1
fi
foxglove_status=0
wait $foxglove || foxglove_status=1
cat "$tmp/foxglove.log"
[ -f "$tmp/lichtblick.log" ] && cat "$tmp/lichtblick.log"
[ $foxglove_status -eq 0 ] && [ $lichtblick_status -eq 0 ]
