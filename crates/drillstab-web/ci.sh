#!/usr/bin/env bash
# Browser tests of `drillstab serve` (crates/drillstab-web/browser/test.mjs): Debian's chromium
# and chromium-driver (installed here if missing), playwright-core from npm (pinned in
# package-lock.json, no browser download), the debug `drillstab` binary.
# Usage: bash crates/drillstab-web/ci.sh [--screenshot docs/img/web_explorer.png]
set -euo pipefail
cd "$(dirname "$0")/../.."
missing=()
command -v chromium >/dev/null || missing+=(chromium)
command -v chromedriver >/dev/null || missing+=(chromium-driver)
command -v npm >/dev/null || missing+=(nodejs npm) # Debian's node 18 is enough for playwright-core 1.57
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get update -qq
  $SUDO env DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${missing[@]}" >/dev/null
fi
cargo build -p drillstab-cli
(cd crates/drillstab-web/browser && npm ci --no-audit --no-fund --silent)
node crates/drillstab-web/browser/test.mjs target/debug/drillstab "$@"
