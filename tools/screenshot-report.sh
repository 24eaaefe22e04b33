#!/bin/sh
# A PNG of a report page as a browser shows it (headless Chromium, no display needed):
#   tools/screenshot-report.sh REPORT/index.html OUT.png [WIDTH,HEIGHT]
# The README's picture is made so from `scenecheck run scenes/stack_failure.yaml --report`.
set -eu
if [ $# -lt 2 ]; then
  echo "usage: $0 REPORT/index.html OUT.png [WIDTH,HEIGHT]" >&2
  exit 2
fi
page=$1
out=$2
size=${3:-1400,1800}
if [ ! -f "$page" ]; then
  echo "$0: $page: no such page" >&2
  exit 2
fi
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
  echo "$0: chromium is not installed (tools/install-deps.sh installs it)" >&2
  exit 2
fi
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
abs=$(cd "$(dirname "$page")" && pwd)/$(basename "$page")
"$browser" --headless --no-sandbox --disable-gpu --disable-dev-shm-usage --hide-scrollbars \
  --user-data-dir="$profile" --virtual-time-budget=3000 --window-size="$size" \
  --screenshot="$out" "file://$abs" >/dev/null 2>&1
[ -s "$out" ] || { echo "$0: $out: no screenshot written" >&2; exit 1; }
