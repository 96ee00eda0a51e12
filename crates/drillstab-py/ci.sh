#!/usr/bin/env bash
# CI for the Python package: a fresh virtual environment, maturin + numpy + pytest from PyPI,
# the wheel built and installed, pytest on crates/drillstab-py/tests/.
#
#   bash crates/drillstab-py/ci.sh            # dev profile (opt-level 1): reuses target/debug
#   DRILLSTAB_PY_PROFILE=release bash crates/drillstab-py/ci.sh
#
# The dev profile shares the artifacts `cargo test --workspace` already built, so run this
# after it; the tests compare with the CLI binary of the same profile (target/debug/drillstab,
# built by the tests' conftest if missing). Exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/../.."
root=$(pwd)
profile=${DRILLSTAB_PY_PROFILE:-dev}
python=${PYTHON:-python3}
venv=$(mktemp -d "${TMPDIR:-/tmp}/drillstab-py-ci.XXXXXX")
trap 'rm -rf "$venv"' EXIT

echo "== venv $venv ($("$python" --version))"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "maturin>=1.9.4,<2" numpy pytest

echo "== wheel (profile $profile)"
target=$(cargo metadata --no-deps --format-version 1 \
    | "$python" -c 'import json, sys; print(json.load(sys.stdin)["target_directory"])')
cargo build --quiet -p drillstab-cli
"$venv/bin/maturin" build --quiet --profile "$profile" \
    --manifest-path crates/drillstab-py/Cargo.toml --out "$venv/wheels" \
    --interpreter "$venv/bin/python"
"$venv/bin/python" -m pip install --quiet --no-index --find-links "$venv/wheels" drillstab

echo "== pytest"
# run from outside the source tree so that the installed wheel is what gets imported
cd "$venv"
DRILLSTAB_CLI="$target/debug/drillstab" \
    "$venv/bin/python" -m pytest -q -p no:cacheprovider "$root/crates/drillstab-py/tests"
