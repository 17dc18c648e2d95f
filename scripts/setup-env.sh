# Shared environment setup for scripts/demo.sh and scripts/test.sh (source it, don't run it).
#
# Idempotent: creates .venv with python3 if it does not exist, installs the pinned development
# requirements (requirements-dev.txt), then builds the Rust extension in release mode and
# installs maglev into the venv with `maturin develop`. Leaves the shell in the repository root
# with REPO_ROOT and VENV set. Set PYTHON to use another interpreter (default: python3, >= 3.11).
#
# Each long step prints a line first, and the build shows cargo's progress (one line per
# crate compiled). The first build compiles the Rust core and its dependencies with full
# optimisation (fat LTO): about 1 minute on a 2-core machine. Later runs rebuild only what
# changed and take seconds.

REPO_ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
VENV="$REPO_ROOT/.venv"
cd "$REPO_ROOT"

if [ ! -d "$VENV" ]; then
    if ! "${PYTHON:-python3}" -c 'import sys; sys.exit(sys.version_info < (3, 11))'; then
        echo "setup-env: maglev needs Python >= 3.11 (found: $("${PYTHON:-python3}" --version 2>&1))" >&2
        return 1 2>/dev/null || exit 1
    fi
    echo "setup-env: creating $VENV" >&2
    "${PYTHON:-python3}" -m venv "$VENV"
fi

export PIP_DISABLE_PIP_VERSION_CHECK=1
echo "setup-env: installing the pinned tools from requirements-dev.txt into .venv (quick when already installed)" >&2
"$VENV/bin/python" -m pip install -q -r "$REPO_ROOT/requirements-dev.txt"
echo "setup-env: building the Rust core and installing maglev (maturin develop --release;" \
     "the first build takes about 1 minute on a 2-core machine, later ones seconds)" >&2
# maturin finds the target environment through VIRTUAL_ENV. Not -q: cargo's progress shows.
VIRTUAL_ENV="$VENV" "$VENV/bin/maturin" develop --release
echo "setup-env: maglev is installed in $VENV" >&2
