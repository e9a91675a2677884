# Sourced by the other scripts: makes sure what the build and the tests need is installed.
# - Debian's clang and libclang-dev: fmi-sys runs bindgen on the official FMI headers.
# - .venv: the pinned Python environment of tests/requirements.txt (fmpy, scipy, control, ...).
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

if ! command -v clang >/dev/null 2>&1 || ! ls /usr/lib/llvm-*/lib/libclang*.so* >/dev/null 2>&1; then
    echo "setup: installing clang and libclang-dev (needed by bindgen in fmi-sys)" >&2
    if [ "$(id -u)" -eq 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-dev >/dev/null
    else
        echo "setup: please run: sudo apt-get install clang libclang-dev" >&2
        exit 1
    fi
fi

VENV="$ROOT/.venv"
STAMP="$VENV/.requirements"
if ! cmp -s "$ROOT/tests/requirements.txt" "$STAMP" 2>/dev/null; then
    echo "setup: creating the Python environment in .venv" >&2
    python3 -m venv "$VENV"
    "$VENV/bin/pip" install -q --disable-pip-version-check -r "$ROOT/tests/requirements.txt"
    cp "$ROOT/tests/requirements.txt" "$STAMP"
fi
PYTHON="$VENV/bin/python"
export ROOT PYTHON
