# Sourced by the other scripts: makes sure what the build and the tests need is installed.
# - Debian's clang and libclang-dev: fmi-sys runs bindgen on the official FMI headers.
# - Debian's libtbb12: the C++ engine in the ecospy wheel (a second SSP master in the tests).
# - ensure_venv: the pinned Python environment of tests/requirements.txt in .venv (fmpy, scipy,
#   python-control, ecospy, pytest), for the tests only.
set -euo pipefail
ROOT=$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)

if ! command -v clang >/dev/null 2>&1 || ! ls /usr/lib/llvm-*/lib/libclang*.so* >/dev/null 2>&1 \
    || ! ls /usr/lib/x86_64-linux-gnu/libtbb.so.12* >/dev/null 2>&1; then
    echo "setup: installing clang, libclang-dev (bindgen in fmi-sys) and libtbb12 (ecospy)" >&2
    if [ "$(id -u)" -eq 0 ]; then
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq clang libclang-dev libtbb12 >/dev/null
    else
        echo "setup: please run: sudo apt-get install clang libclang-dev libtbb12" >&2
        exit 1
    fi
fi

VENV="$ROOT/.venv"
PYTHON="$VENV/bin/python"
export ROOT PYTHON

ensure_venv() {
    local stamp="$VENV/.requirements"
    if ! cmp -s "$ROOT/tests/requirements.txt" "$stamp" 2>/dev/null; then
        echo "setup: creating the Python environment in .venv" >&2
        python3 -m venv "$VENV"
        "$VENV/bin/pip" install -q --disable-pip-version-check -r "$ROOT/tests/requirements.txt"
        cp "$ROOT/tests/requirements.txt" "$stamp"
    fi
}
