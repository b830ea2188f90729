# Sourced by demo.sh and test.sh (from the repository root): makes .venv, installs the pinned
# tools, builds the rnnik wheel with maturin and installs it, then activates the venv.
# Re-running reuses the venv and cargo's build cache.

python_env_setup() {
    local python="${PYTHON:-python3}"
    if [ ! -x .venv/bin/python ]; then
        echo "==> creating .venv with $("$python" --version 2>&1)"
        "$python" -m venv .venv
    fi
    # shellcheck disable=SC1091
    source .venv/bin/activate
    echo "==> installing python/requirements-dev.txt"
    python -m pip install --quiet --disable-pip-version-check -r python/requirements-dev.txt
    echo "==> building the rnnik wheel (maturin, release)"
    local wheels=target/wheels-rnnik
    rm -rf "$wheels"
    maturin build --release --quiet --out "$wheels"
    local wheel
    wheel=$(ls "$wheels"/rnnik-*.whl)
    echo "==> installing $wheel"
    python -m pip install --quiet --disable-pip-version-check --force-reinstall --no-deps "$wheel"
    python -m pip check --disable-pip-version-check
}
