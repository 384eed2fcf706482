#!/usr/bin/env bash
# Create (or refresh) a Python virtual environment with pinned packages.
#
#   bash bench/setup_venv.sh [VENV_DIR REQUIREMENTS]
#
# Default: bench/.venv with bench/requirements.txt (the reference-solution tooling).
# Idempotent: an existing venv is reused and pip only installs what is missing. On a fresh
# Debian or Ubuntu machine without the venv module (package python3-venv), it is installed
# with apt-get when that is possible. The last line printed is the venv's python path, so
# callers can do
#   PY=$(bash bench/setup_venv.sh | tail -n 1)
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
venv="${1:-$here/.venv}"
requirements="${2:-$here/requirements.txt}"
py="$venv/bin/python"

if ! command -v python3 >/dev/null 2>&1; then
    echo "setup_venv.sh: python3 is required (Debian/Ubuntu: apt-get install python3 python3-venv)" >&2
    exit 1
fi
if [ ! -x "$py" ]; then
    if ! python3 -m venv "$venv" >/dev/null 2>&1; then
        rm -rf "$venv"
        if command -v apt-get >/dev/null 2>&1; then
            echo "setup_venv.sh: installing the Python venv module (python3-venv)" >&2
            SUDO=$(command -v sudo || true)
            $SUDO apt-get update -qq >&2
            $SUDO apt-get install -y -qq python3-venv >&2
        fi
        python3 -m venv "$venv" || {
            echo "setup_venv.sh: could not create $venv: install the venv module of python3" >&2
            exit 1
        }
    fi
fi
# The venv is not part of the source tree.
echo '*' > "$venv/.gitignore"
"$py" -m pip install --quiet --disable-pip-version-check -r "$requirements" >&2
echo "$py"
