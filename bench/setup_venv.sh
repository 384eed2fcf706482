#!/usr/bin/env bash
# Create (or refresh) bench/.venv with the pinned reference-solution tooling.
# Idempotent: an existing venv is reused and pip only installs what is missing.
# The last line printed is the venv's python path, so callers can do
#   PY=$(bash bench/setup_venv.sh | tail -n 1)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv"
py="$venv/bin/python"

if [ ! -x "$py" ]; then
    python3 -m venv "$venv"
fi
"$py" -m pip install --quiet --disable-pip-version-check -r "$here/requirements.txt"
echo "$py"
