#!/usr/bin/env bash
# Installs what snakec's test suite needs on a fresh Debian 12 machine: the AVR
# toolchain, Arduino core and simavr (firmware builds and simulation), urdfdom's
# check_urdf and admesh (URDF/STL checks), cmake and ninja-build (to build the Manifold
# mesh kernel under manifold-rs), and a pinned Python venv at
# .venv-validators/ with MuJoCo, PyBullet, trimesh, manifold3d and yourdfpy, plus the
# Python package's build and test dependencies (maturin, Gymnasium, pyarrow, polars,
# Ray, pytest, hypothesis). It then builds the snakec wheel (crates/snakec-py) with
# maturin and installs it into the venv, so that pytest tests the current source.
# It is idempotent: when everything is present it verifies and rebuilds the wheel
# (incremental: a few seconds when the Rust code is unchanged).
# Called by the test command and .ci/run. SNAKEC_SKIP_SETUP=1 skips it entirely.
set -euo pipefail

log() { printf 'setup: %s\n' "$*"; }
warn() { printf 'setup: WARNING: %s\n' "$*" >&2; }

if [ "${SNAKEC_SKIP_SETUP:-}" = "1" ]; then
    log "skipped (SNAKEC_SKIP_SETUP=1)"
    exit 0
fi

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
REQ="$ROOT/scripts/requirements-validators.txt"
REQ_PY="$ROOT/scripts/requirements-python.txt"
VENV="$ROOT/.venv-validators"
STAMP="$VENV/.snakec-requirements.stamp"

REQUIRED_DEBS=(gcc-avr avr-libc binutils-avr arduino-core-avr simavr libsimavr-dev
               liburdfdom-tools admesh cmake ninja-build g++)   # cmake, ninja, g++ build manifold-rs
OPTIONAL_DEBS=(openscad)   # only for a benchmark: a failed install is a warning

SUDO=()
if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
        SUDO=(sudo)
    else
        warn "not root and sudo not found; apt-get will likely fail"
    fi
fi

APT_LOG="$(mktemp -t snakec-setup-apt.XXXXXX)"
trap 'rm -f "$APT_LOG"' EXIT

apt_run() {
    # Quiet apt-get; its output is shown only when it fails.
    if ! "${SUDO[@]}" env DEBIAN_FRONTEND=noninteractive apt-get "$@" >"$APT_LOG" 2>&1; then
        tail -n 30 "$APT_LOG" >&2
        return 1
    fi
}

# Prints those of the given Debian packages that are not fully installed.
missing_debs() {
    local installed
    installed="$(dpkg-query -W -f='${Package} ${Status}\n' "$@" 2>/dev/null \
                 | awk '$NF == "installed" { sub(/:.*/, "", $1); print $1 }' || true)"
    local p
    for p in "$@"; do
        if ! grep -qxF "$p" <<<"$installed"; then
            printf '%s\n' "$p"
        fi
    done
}

# --- Build prerequisites only (bin/snakec) ------------------------------------
# The mesh kernel (manifold-rs) is C++ built with cmake and ninja; a fresh machine has
# neither. `setup.sh --build-deps` installs just those, for running snakec itself.
BUILD_DEBS=(cmake ninja-build g++)
if [ "${1:-}" = "--build-deps" ]; then
    mapfile -t missing_build < <(missing_debs "${BUILD_DEBS[@]}")
    if [ "${#missing_build[@]}" -gt 0 ]; then
        log "installing build prerequisites: ${missing_build[*]} …"
        apt_run update -q
        apt_run install -y -q --no-install-recommends "${missing_build[@]}"
    fi
    exit 0
fi

# --- Python interpreter for the venv ----------------------------------------
PY="${SNAKEC_PYTHON:-}"
if [ -z "$PY" ]; then
    if command -v python3.11 >/dev/null 2>&1; then PY=python3.11; else PY=python3; fi
fi
if ! command -v "$PY" >/dev/null 2>&1; then
    echo "setup: ERROR: no Python interpreter ($PY) found" >&2
    exit 1
fi
PY_VERSION="$("$PY" -c 'import sys; print("%d.%d.%d" % sys.version_info[:3])')"
case "$PY_VERSION" in
    3.11.*) ;;
    *) warn "Python $PY_VERSION found; the pins in $(basename "$REQ") are chosen for 3.11" ;;
esac

want_hash="$(cat "$REQ" "$REQ_PY" | sha256sum | cut -d' ' -f1) python-$PY_VERSION"
venv_ok=0
if [ -x "$VENV/bin/python" ] && [ -f "$STAMP" ] && [ "$(cat "$STAMP")" = "$want_hash" ] \
   && "$VENV/bin/python" -c '' >/dev/null 2>&1; then
    venv_ok=1
fi

# --- Node.js and Chromium: Debian packages (tests/browser/) --------------------
# The report's 3D viewer is checked in headless Chromium, and the glTF files with the
# Khronos glTF-Validator, both from Node.js scripts. A fresh machine has node and npm
# preinstalled (Node 20); Debian's own nodejs (18) is only the fallback when they are not.
REQUIRED_DEBS+=(chromium)
if ! command -v node >/dev/null 2>&1; then
    REQUIRED_DEBS+=(nodejs npm)
elif ! command -v npm >/dev/null 2>&1; then
    REQUIRED_DEBS+=(npm)
fi

# --- Debian packages ---------------------------------------------------------
mapfile -t missing < <(missing_debs "${REQUIRED_DEBS[@]}")
mapfile -t missing_opt < <(missing_debs "${OPTIONAL_DEBS[@]}")
# Debian's own python3 needs python3.X-venv for `-m venv` (ensurepip).
if [ "$venv_ok" = 0 ] && ! "$PY" -c 'import ensurepip' >/dev/null 2>&1; then
    missing+=("python${PY_VERSION%.*}-venv")
fi

if [ "${#missing[@]}" -gt 0 ] || [ "${#missing_opt[@]}" -gt 0 ]; then
    t0=$SECONDS
    log "apt-get update …"
    apt_run update -q
    if [ "${#missing[@]}" -gt 0 ]; then
        log "installing Debian packages: ${missing[*]} …"
        apt_run install -y -q --no-install-recommends "${missing[@]}"
    fi
    if [ "${#missing_opt[@]}" -gt 0 ]; then
        log "installing optional Debian packages: ${missing_opt[*]} …"
        apt_run install -y -q --no-install-recommends "${missing_opt[@]}" \
            || warn "could not install ${missing_opt[*]} (benchmark only; continuing)"
    fi
    log "Debian packages done in $((SECONDS - t0)) s"
else
    log "Debian packages up to date"
fi

# --- Python venv -------------------------------------------------------------
if [ "$venv_ok" = 1 ]; then
    log "venv up to date"
else
    t0=$SECONDS
    log "creating $(basename "$VENV")/ with $PY ($PY_VERSION) …"
    rm -rf "$VENV"
    "$PY" -m venv "$VENV"
    log "installing pinned packages from $(basename "$REQ") and $(basename "$REQ_PY") (wheels only) …"
    PIP_LOG="$VENV/.pip-install.log"
    if ! "$VENV/bin/python" -m pip install --disable-pip-version-check --no-input \
            --only-binary=:all: -r "$REQ" -r "$REQ_PY" >"$PIP_LOG" 2>&1; then
        tail -n 30 "$PIP_LOG" >&2
        echo "setup: ERROR: pip install failed (full log: $PIP_LOG)" >&2
        exit 1
    fi
    printf '%s\n' "$want_hash" >"$STAMP"
    log "venv ready in $((SECONDS - t0)) s"
fi

# --- npm packages (node_modules/) for tests/browser/ and the viewer bundle -----
# `npm ci` installs exactly package-lock.json's versions; it runs only when node_modules/
# is missing or was installed from another lock file (its hash is kept in a stamp).
NPM_STAMP="$ROOT/node_modules/.snakec-lock.stamp"
npm_want="$(sha256sum "$ROOT/package-lock.json" | cut -d' ' -f1)"
case "$(node --version 2>/dev/null)" in
    v1[0-9].*) warn "Node.js $(node --version) found; playwright-core in package.json needs Node 20 or later" ;;
esac
if [ -d "$ROOT/node_modules" ] && [ -f "$NPM_STAMP" ] && [ "$(cat "$NPM_STAMP")" = "$npm_want" ]; then
    log "node_modules up to date"
else
    t0=$SECONDS
    log "npm ci (package-lock.json) …"
    NPM_LOG="${TMPDIR:-/tmp}/snakec-npm-ci.log"
    if ! (cd "$ROOT" && npm ci --no-audit --no-fund) >"$NPM_LOG" 2>&1; then
        tail -n 30 "$NPM_LOG" >&2
        echo "setup: ERROR: npm ci failed (full log: $NPM_LOG)" >&2
        exit 1
    fi
    printf '%s\n' "$npm_want" >"$NPM_STAMP"
    log "node_modules ready in $((SECONDS - t0)) s"
fi

# --- The snakec wheel ---------------------------------------------------------
# Built from the current source every run (cargo makes it incremental) and installed
# over the previous one, so that the Python tests never see a stale package.
t0=$SECONDS
WHEELS="$ROOT/target/wheels"
rm -f "$WHEELS"/snakec-*.whl
WHEEL_LOG="$VENV/.wheel-build.log"
if ! "$VENV/bin/maturin" build --release --strip --locked -m "$ROOT/crates/snakec-py/Cargo.toml" \
        --out "$WHEELS" >"$WHEEL_LOG" 2>&1; then
    tail -n 30 "$WHEEL_LOG" >&2
    echo "setup: ERROR: building the snakec wheel failed (full log: $WHEEL_LOG)" >&2
    exit 1
fi
if ! "$VENV/bin/python" -m pip install --disable-pip-version-check --no-input --no-deps \
        --force-reinstall "$WHEELS"/snakec-*.whl >>"$WHEEL_LOG" 2>&1; then
    tail -n 30 "$WHEEL_LOG" >&2
    echo "setup: ERROR: installing the snakec wheel failed (full log: $WHEEL_LOG)" >&2
    exit 1
fi
log "snakec wheel built and installed in $((SECONDS - t0)) s"

# --- Verification ------------------------------------------------------------
failed=()
check() {   # check DESCRIPTION COMMAND...
    local what="$1"; shift
    if ! "$@" >/dev/null 2>&1; then failed+=("$what"); fi
}
check "avr-gcc --version"  avr-gcc --version
check "avr-g++ present"    command -v avr-g++
check "simavr present"     command -v simavr
check "check_urdf present" command -v check_urdf
check "admesh --version"   admesh --version
check "/usr/include/simavr/sim_avr.h" test -f /usr/include/simavr/sim_avr.h
check "Arduino AVR core"   test -f /usr/share/arduino/hardware/arduino/avr/cores/arduino/Arduino.h
check "venv imports (mujoco, pybullet, trimesh, manifold3d, numpy, yourdfpy)" \
    "$VENV/bin/python" -c 'import mujoco, pybullet, trimesh, manifold3d, numpy, yourdfpy'
check "venv imports (snakec, gymnasium, pyarrow, polars, ray, pytest, hypothesis)" \
    "$VENV/bin/python" -c 'import snakec, snakec.envs, gymnasium, pyarrow, polars, ray, pytest, hypothesis'
# Node.js, Chromium and the npm packages of tests/browser/.
check "node --version"     node --version
check "/usr/bin/chromium --version" /usr/bin/chromium --version
check "node_modules/gltf-validator" test -f "$ROOT/node_modules/gltf-validator/package.json"
check "node_modules/playwright-core" test -f "$ROOT/node_modules/playwright-core/package.json"
command -v openscad >/dev/null 2>&1 || warn "openscad not available (benchmark only)"

if [ "${#failed[@]}" -gt 0 ]; then
    echo "setup: ERROR: environment check failed:" >&2
    printf 'setup:   - %s\n' "${failed[@]}" >&2
    exit 1
fi
log "environment OK"
