#!/usr/bin/env bash
# Lints the contract (api/openapi.yaml) with Redocly's CLI under its strict rules (redocly.yaml:
# every warning is an error). The CLI comes from the npm registry, pinned, into the build folder;
# npm itself from Debian when missing.
set -euo pipefail
cd "$(dirname "$0")/.."
REDOCLY_VERSION=1.34.3
dir="${BUILD_DIR:-build}/redocly-${REDOCLY_VERSION}"
if ! command -v npm >/dev/null; then
  SUDO=""
  if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get install -y -q --no-install-recommends npm >/dev/null ||
    { $SUDO apt-get update -q >/dev/null && $SUDO apt-get install -y -q --no-install-recommends npm >/dev/null; }
fi
if [ ! -x "$dir/node_modules/.bin/redocly" ]; then
  mkdir -p "$dir"
  npm install --prefix "$dir" --no-audit --no-fund --loglevel=error \
    "@redocly/cli@${REDOCLY_VERSION}" >/dev/null
fi
"$dir/node_modules/.bin/redocly" lint --config api/redocly.yaml --format stylish api/openapi.yaml
