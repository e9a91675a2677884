# Sourced by the other scripts: makes sure what the build and the tests need is installed.
# - Debian's clang and libclang-dev: fmi-sys runs bindgen on the official FMI headers.
# - Debian's libtbb12: the C++ engine in the ecospy wheel (a second SSP master in the tests).
# - ensure_venv: the pinned Python environment of tests/requirements.txt in .venv (fmpy, scipy,
#   python-control, ecospy, pytest), for the tests only.
# - ensure_python_package: the harness's Python package (python/: PyO3, built by maturin from
#   the venv) installed into .venv, editable, so the tests import the tree's own build.
# - ensure_wheelhouse: the wheels a user's fresh venv pulls in beside heli's (numpy, pandas, and
#   fmpy for the README's example), downloaded once, so that tests/test_wheel.py installs offline.
# - ensure_tools: zig and cargo-zigbuild (pinned, from PyPI, in ~/.cache/heli-fmu/tools: outside
#   the work tree, since zig names its library folder relative to the working directory when it
#   lies below it, which bindgen's include paths then miss), on PATH: heli dist cross-builds
#   linux64 (against glibc 2.17), win64 and darwin64 with them.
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

ensure_python_package() {
    # Rebuilt every time (cargo makes it a no-op when nothing changed); its output only if it
    # fails.
    local log
    if ! log=$(VIRTUAL_ENV="$VENV" PATH="$VENV/bin:$PATH" "$VENV/bin/maturin" develop --release \
        -q -m "$ROOT/python/Cargo.toml" 2>&1); then
        echo "$log" >&2
        echo "setup: building the Python package (python/) failed" >&2
        return 1
    fi
}

WHEELHOUSE="${XDG_CACHE_HOME:-$HOME/.cache}/heli-fmu/wheelhouse"
export WHEELHOUSE
ensure_wheelhouse() {
    local want
    want=$(grep -iE '^(numpy|pandas|fmpy)==' "$ROOT/tests/requirements.txt" | tr '\n' ' ')
    if [ "$(cat "$WHEELHOUSE/.pinned" 2>/dev/null)" != "$want" ]; then
        echo "setup: downloading $want into $WHEELHOUSE" >&2
        # shellcheck disable=SC2086
        python3 -m pip download -q --disable-pip-version-check -d "$WHEELHOUSE" $want
        echo "$want" > "$WHEELHOUSE/.pinned"
    fi
}

TOOLS="${XDG_CACHE_HOME:-$HOME/.cache}/heli-fmu/tools"
ensure_tools() {
    local want="ziglang==0.15.2 cargo-zigbuild==0.20.1"
    if [ "$(cat "$TOOLS/.pinned" 2>/dev/null)" != "$want" ]; then
        echo "setup: installing $want in $TOOLS" >&2
        python3 -m venv "$TOOLS"
        # shellcheck disable=SC2086
        "$TOOLS/bin/pip" install -q --disable-pip-version-check $want
        echo "$want" > "$TOOLS/.pinned"
    fi
    export PATH="$TOOLS/bin:$PATH"
    # aarch64-linux, win64, darwin64 and aarch64-darwin: the Rust targets; mingw-w64's dlltool
    # (zig links win64, rustc's import libraries need it); LLVM's lipo joins darwin64's x86_64
    # and arm64 libraries into one universal file.
    local target
    for target in aarch64-unknown-linux-gnu x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin; do
        if ! rustup target list --installed 2>/dev/null | grep -qx "$target"; then
            echo "setup: rustup target add $target" >&2
            rustup target add "$target" >&2
        fi
    done
    apt_install x86_64-w64-mingw32-dlltool binutils-mingw-w64-x86-64
    ls /usr/lib/llvm-*/bin/llvm-lipo >/dev/null 2>&1 || apt_install llvm-lipo llvm
}

# apt_install COMMAND PACKAGE...: installs the packages (as root) unless COMMAND exists.
apt_install() {
    local command=$1
    shift
    command -v "$command" >/dev/null 2>&1 && return
    apt_packages "$@"
}

# apt_install_for FILE PACKAGE...: installs the packages (as root) unless FILE exists.
apt_install_for() {
    local file=$1
    shift
    [ -e "$file" ] && return
    apt_packages "$@"
}

apt_packages() {
    if [ "$(id -u)" -eq 0 ]; then
        echo "setup: installing $*" >&2
        apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "$@" >/dev/null
    else
        echo "setup: please run: sudo apt-get install $*" >&2
        exit 1
    fi
}

# The Rust checks beyond the build: the toolchain of the declared minimum supported Rust
# version (rust-version in Cargo.toml, every crate inherits it), and the WebAssembly target
# the model crates must build for.
MSRV=$(sed -n 's/^rust-version = "\(.*\)"$/\1/p' "$ROOT/Cargo.toml")
export MSRV
ensure_rust_checks() {
    if ! rustup run "$MSRV" rustc --version >/dev/null 2>&1; then
        echo "setup: rustup toolchain install $MSRV (the declared rust-version)" >&2
        rustup toolchain install "$MSRV" --profile minimal >&2
    fi
    if ! rustup target list --installed 2>/dev/null | grep -qx wasm32-unknown-unknown; then
        echo "setup: rustup target add wasm32-unknown-unknown" >&2
        rustup target add wasm32-unknown-unknown >&2
    fi
}

# The tests of the win64 binaries: mingw-w64's gcc builds a loader, Wine runs it; of the
# aarch64-linux binaries: zig builds a loader, qemu-user runs it with Debian's arm64 glibc; the
# browser tests of heli lab drive Debian's chromium (Playwright, from tests/requirements.txt).
ensure_test_tools() {
    apt_install qemu-aarch64 qemu-user
    apt_install_for /usr/aarch64-linux-gnu/lib/ld-linux-aarch64.so.1 libc6-arm64-cross
    apt_install x86_64-w64-mingw32-gcc gcc-mingw-w64-x86-64
    apt_install wine wine64
    apt_install chromium chromium
    ensure_arm64_python
    # Wine's prefix, made once and waited for: made by a test's first Wine run instead, its
    # update in the background can fail the runs that follow without a word.
    if [ ! -f "${WINEPREFIX:-$HOME/.wine}/system.reg" ]; then
        echo "setup: making Wine's prefix" >&2
        WINEDEBUG=-all wineboot --init >/dev/null 2>&1 || true
        wineserver -w
    fi
}

# Debian's Python for arm64, unpacked (not installed) into ~/.cache/heli-fmu/arm64-python: the
# aarch64 wheel's extension is imported and run under qemu-user with it (tests/test_wheel.py).
ARM64_PYTHON="${XDG_CACHE_HOME:-$HOME/.cache}/heli-fmu/arm64-python"
export ARM64_PYTHON
ensure_arm64_python() {
    local packages=(python3.11-minimal libpython3.11-minimal libpython3.11-stdlib libexpat1 zlib1g)
    [ "$(cat "$ARM64_PYTHON/.packages" 2>/dev/null)" = "${packages[*]}" ] && return
    if [ "$(id -u)" -ne 0 ]; then
        echo "setup: please run as root once (dpkg --add-architecture arm64, for ${packages[*]})" >&2
        exit 1
    fi
    echo "setup: unpacking Debian's arm64 ${packages[*]} into $ARM64_PYTHON" >&2
    dpkg --print-foreign-architectures | grep -qx arm64 || dpkg --add-architecture arm64
    apt-get update -qq
    local debs
    debs=$(mktemp -d)
    chmod a+rwx "$debs" # apt's download sandbox (user _apt) writes there
    (cd "$debs" && apt-get download -qq "${packages[@]/%/:arm64}")
    rm -rf "$ARM64_PYTHON"
    for deb in "$debs"/*.deb; do dpkg -x "$deb" "$ARM64_PYTHON"; done
    rm -rf "$debs"
    echo "${packages[*]}" > "$ARM64_PYTHON/.packages"
}

