#!/usr/bin/env bash
# The README's run command: set up (idempotent) and run the stand on its embedded defaults.
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install -q -e . 2>&1 | grep -v -i "running pip as the 'root' user" || true
python3 -m app run "$@"
