#!/usr/bin/env bash
# Sets up everything wmr-sense needs on a Debian machine: the system library Open3D loads
# (libusb-1.0-0), a virtual environment .venv and the package with its dev and dask extras.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PYTHON:-python3}
if ! "$PY" -c 'import sys; sys.exit(0 if sys.version_info >= (3, 10) else 1)' 2>/dev/null; then
    echo "error: wmr-sense needs Python >= 3.10 (found: $("$PY" --version 2>&1 || echo none))" >&2
    exit 2
fi

have_libusb() { ldconfig -p 2>/dev/null | grep -q 'libusb-1.0.so.0'; }
if ! have_libusb; then
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
        echo "setup: installing Debian package libusb-1.0-0 (Open3D needs it at import time)"
        apt-get update -qq >/dev/null
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libusb-1.0-0 >/dev/null
    else
        echo "error: Open3D needs the system library libusb-1.0; install the Debian package libusb-1.0-0" \
             "(as root: apt-get install -y libusb-1.0-0) and run this again" >&2
        exit 2
    fi
fi

if [ ! -x .venv/bin/python ]; then
    echo "setup: creating the virtual environment .venv"
    "$PY" -m venv .venv
fi
stamp=.venv/.wmr-sense-installed
if [ ! -f "$stamp" ] || [ pyproject.toml -nt "$stamp" ]; then
    echo "setup: installing wmr-sense and its dependencies into .venv (a few minutes the first time)"
    .venv/bin/python -m pip install -q --upgrade pip 2>/dev/null >/dev/null || true
    # open3d-cpu and open3d install the same module: an environment made with the full build
    # drops it before the CPU-only build (the dependency on Linux x86-64) goes in
    if [ "$(uname -s)-$(uname -m)" = Linux-x86_64 ] && .venv/bin/python -m pip show -q open3d >/dev/null 2>&1; then
        .venv/bin/python -m pip uninstall -q -y open3d >/dev/null 2>&1 || true
    fi
    if ! .venv/bin/python -m pip install -q -e '.[dev,dask]' > .venv/install.log 2>&1; then
        cat .venv/install.log >&2
        echo "error: installing wmr-sense into .venv failed (log above, also in .venv/install.log)" >&2
        exit 2
    fi
    echo "setup: compiling the simulator's ray and sensor loops into Numba's cache (once)"
    if ! .venv/bin/python -c "import wmr_sense.studies.warm" > .venv/compile.log 2>&1; then
        cat .venv/compile.log >&2
        echo "error: wmr-sense installed but does not load (log above, also in .venv/compile.log)" >&2
        exit 2
    fi
    touch "$stamp"
fi
