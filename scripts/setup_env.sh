#!/usr/bin/env bash
# Creates (or refreshes) the project's Python virtual environment .venv in the repository root,
# installs the pinned requirements of scripts/requirements.txt into it, and the package
# tankslosh (python/) in editable mode, so that `import tankslosh` and its commands
# (.venv/bin/tankslosh-*) use the checkout's sources.
#
# Idempotent and quiet when nothing changed: a stamp file .venv/.requirements.sha256 holds the
# hash of requirements.txt, python/pyproject.toml and the interpreter's version; when it
# differs the environment is rebuilt from scratch (so no package that was unpinned meanwhile
# lingers).
#
# Needs only a Python 3 interpreter (python3, or the one named by $PYTHON) and PyPI. Where
# `python3 -m venv` cannot bootstrap pip (Debian's python3 without the python3-venv package has
# no ensurepip), it falls back to virtualenv installed with the interpreter's pip into a scratch
# folder, and then, when running as root with apt-get, to installing python3-venv.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$ROOT/.venv"
REQ="$ROOT/scripts/requirements.txt"
PROJECT="$ROOT/python/pyproject.toml"
STAMP="$VENV/.requirements.sha256"
PY="${PYTHON:-python3}"

log() { printf 'setup_env: %s\n' "$*" >&2; }

if ! command -v "$PY" >/dev/null 2>&1; then
    log "no Python interpreter '$PY' found: install Python 3 (3.11 is tested) or set PYTHON"
    exit 1
fi

py_version="$("$PY" -c 'import sys; print(sys.version.split()[0])')"
want="$( { cat "$REQ" "$PROJECT"; echo "python $py_version"; } | sha256sum | cut -d' ' -f1)"

if [[ -x "$VENV/bin/python" && -f "$STAMP" && "$(cat "$STAMP")" == "$want" ]] \
    && "$VENV/bin/python" -c 'import fmpy, numpy, matplotlib, pytest, tqdm, meshio, pandas, dask.distributed, tankslosh' 2>/dev/null; then
    exit 0 # up to date
fi

make_venv() {
    rm -rf "$VENV"
    # 1. the standard library's venv (with ensurepip)
    if "$PY" -m venv "$VENV" >/dev/null 2>&1 && [[ -x "$VENV/bin/pip" ]]; then
        return 0
    fi
    rm -rf "$VENV"
    # 2. virtualenv, installed by the interpreter's own pip into a scratch folder (no --user:
    #    PEP 668 "externally managed" interpreters refuse user installs)
    if "$PY" -m pip --version >/dev/null 2>&1; then
        local scratch
        scratch="$(mktemp -d)"
        if "$PY" -m pip install --quiet --disable-pip-version-check --target "$scratch" virtualenv \
            && PYTHONPATH="$scratch" "$PY" -m virtualenv --quiet "$VENV"; then
            rm -rf "$scratch"
            return 0
        fi
        rm -rf "$scratch" "$VENV"
    fi
    # 3. Debian/Ubuntu: the python3-venv package provides ensurepip
    if [[ "$(id -u)" == 0 ]] && command -v apt-get >/dev/null 2>&1; then
        log "installing python3-venv with apt-get"
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null \
            || { apt-get update -qq >/dev/null && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq python3-venv >/dev/null; }
        if "$PY" -m venv "$VENV" >/dev/null 2>&1 && [[ -x "$VENV/bin/pip" ]]; then
            return 0
        fi
    fi
    log "cannot create a virtual environment with $PY: install the python3-venv package (Debian/Ubuntu) or virtualenv"
    return 1
}

log "creating $VENV (Python $py_version) and installing scripts/requirements.txt"
make_venv
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-input -r "$REQ"
# the package itself, editable, with the pinned setuptools of requirements.txt (no other build
# environment, no dependency resolution beyond the pins)
"$VENV/bin/python" -m pip install --quiet --disable-pip-version-check --no-input --no-deps \
    --no-build-isolation -e "$ROOT/python"
echo "$want" >"$STAMP"
log "ready: $VENV"
