#!/usr/bin/env bash
# The README's test command: set up (idempotent) and run the whole test suite.
# The browser tests drive Debian's Chromium: installed here when missing and we may (root).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install -q -e '.[dev]' 2>&1 | grep -v -i "running pip as the 'root' user" || true
if ! command -v chromium >/dev/null 2>&1 && [ -z "${STAND_CHROMIUM:-}" ]; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null 2>&1; then
        echo "installing Debian's chromium for the browser tests"
        (apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium) >/dev/null
    else
        echo "error: the browser tests need Debian's chromium: sudo apt-get install -y chromium" >&2
        exit 2
    fi
fi
python3 -m pytest -q --durations=15 "$@"
