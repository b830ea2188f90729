#!/usr/bin/env bash
# The test command, from a clean clone: Rust formatting, lints, docs and tests, then the Python
# package built as a wheel into .venv, its stubs checked against the module, its types checked,
# and its tests run (headless Chromium installed first, for the viewer's browser tests).
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
export MPLBACKEND=Agg
start=$SECONDS
elapsed() { echo "    ($(( SECONDS - $1 )) s)"; }

t=$SECONDS; echo "==> cargo fmt --check"
cargo fmt --all --check
elapsed "$t"

t=$SECONDS; echo "==> cargo clippy --workspace --all-targets -- -D warnings"
cargo clippy --workspace --all-targets -- -D warnings
elapsed "$t"

t=$SECONDS; echo "==> cargo doc --workspace --no-deps (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps
elapsed "$t"

t=$SECONDS; echo "==> cargo test --workspace --release"
cargo test --workspace --release
elapsed "$t"

python_start=$SECONDS
# shellcheck source=scripts/python-env.sh
source scripts/python-env.sh
t=$SECONDS
python_env_setup
elapsed "$t"

# The `ray` extra: rnnik.distributed and `rnnik reach --ray`. Its tests (python/tests/
# test_distributed.py) start one local Ray cluster of 2 CPUs and run with pytest below.
t=$SECONDS; echo "==> pip install -r python/requirements-ray.txt (the ray extra)"
python -m pip install --quiet --disable-pip-version-check -r python/requirements-ray.txt
python -m pip check --disable-pip-version-check
elapsed "$t"

t=$SECONDS; echo "==> mypy.stubtest rnnik._rnnik"
python -m rnnik._stubgen --check --stubs python/rnnik/_rnnik.pyi
python -m mypy.stubtest rnnik._rnnik --allowlist python/stubtest-allowlist.txt
elapsed "$t"

t=$SECONDS; echo "==> mypy (strict) python/rnnik"
python -m mypy
elapsed "$t"

t=$SECONDS; echo "==> headless Chromium for the viewer's browser tests (Debian's chromium, chromium-driver)"
if ! command -v chromium >/dev/null 2>&1 || [ ! -x /usr/bin/chromedriver ]; then
    if [ "$(id -u)" -eq 0 ] && command -v apt-get >/dev/null 2>&1; then
        apt-get update -qq
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq chromium chromium-driver >/dev/null
    else
        echo "    not installed, and installing needs root and apt-get: the browser tests skip (and fail under CI)"
    fi
fi
elapsed "$t"

t=$SECONDS; echo "==> pytest python/tests"
python -m pytest python/tests
elapsed "$t"

echo "==> python part: $(( SECONDS - python_start )) s, all: $(( SECONDS - start )) s"
