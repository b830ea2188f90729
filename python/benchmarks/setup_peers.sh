#!/usr/bin/env bash
# Create .venv-peers/ at the repository root with the peer IK libraries pinned in
# requirements-peers.txt and rnnik itself (pip install <repo root>, maturin build backend).
# Not part of CI. Usage: bash python/benchmarks/setup_peers.sh
# Environment: PYTHON (interpreter for the venv, default python3.11 or python3),
#              VENV (default <repo root>/.venv-peers), SKIP_RNNIK=1 to install the peers only.
set -uo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
root="$(cd "$here/../.." && pwd)"
venv="${VENV:-$root/.venv-peers}"
if [ -z "${PYTHON:-}" ]; then
    if command -v python3.11 >/dev/null 2>&1; then PYTHON=python3.11; else PYTHON=python3; fi
fi

if [ ! -x "$venv/bin/python" ]; then
    echo "creating $venv with $PYTHON"
    "$PYTHON" -m venv "$venv" || { echo "error: could not create $venv" >&2; exit 1; }
fi
py="$venv/bin/python"
"$py" -m pip install --quiet --upgrade pip || echo "warning: could not upgrade pip" >&2

# One requirement at a time (large wheels: drake is ~200 MB), so a peer that does not install
# on this machine is reported and skipped instead of stopping the others.
failed=()
while IFS= read -r line || [ -n "$line" ]; do
    req="${line%%#*}"
    req="$(echo "$req" | tr -d '[:space:]')"
    [ -z "$req" ] && continue
    echo "pip install $req"
    if ! "$py" -m pip install --quiet --default-timeout=300 "$req"; then
        echo "warning: $req did not install" >&2
        failed+=("$req")
    fi
done < "$here/requirements-peers.txt"

# rnnik itself, built from the working tree (release build through maturin).
rnnik_status="skipped (SKIP_RNNIK=1)"
if [ -z "${SKIP_RNNIK:-}" ]; then
    if [ -f "$root/pyproject.toml" ]; then
        echo "pip install $root (rnnik, maturin build; this compiles the Rust core)"
        "$py" -m pip uninstall --quiet --yes rnnik >/dev/null 2>&1 || true
        if "$py" -m pip install --default-timeout=300 "$root"; then
            rnnik_status="installed"
        else
            rnnik_status="FAILED to build/install (the benchmark still runs the peers)"
            failed+=("rnnik")
        fi
    else
        rnnik_status="not installed: no pyproject.toml at the repository root yet (the benchmark still runs the peers)"
    fi
fi

echo
echo "peers venv: $venv"
"$py" -m pip list 2>/dev/null | grep -i -E '^(roboticstoolbox-python|pin|mink|mujoco|drake|pytracik|rnnik|numpy) ' || true
echo "rnnik: $rnnik_status"
if [ ${#failed[@]} -gt 0 ]; then
    echo "did not install: ${failed[*]}"
fi
echo "run: $venv/bin/python $here/compare_peers.py [--quick] [--json PATH]"
exit 0
