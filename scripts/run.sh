#!/usr/bin/env bash
# The README's run command: set up (idempotent), then start the browser stand on its
# embedded defaults at http://127.0.0.1:8080/ (pass --port, --host, a scenario, ...).
set -euo pipefail
cd "$(dirname "$0")/.."
python3 -m pip install -q -e . 2>&1 | grep -v -i "running pip as the 'root' user" || true
exec python3 -m app serve "$@"
