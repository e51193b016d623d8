#!/usr/bin/env bash
# The whole test suite: every Rust test of the workspace (unit, integration,
# CLI, doc tests), then the Python wheel built and installed into a fresh
# virtual environment and its pytest suite (which also runs mypy's stubtest
# and compares with the CLI). Run from anywhere; exits non-zero on any failure.
# Needs only the Rust toolchain and Python 3.9+ with pip and venv: maturin,
# numpy, pytest, mypy, mcap, matplotlib, pandas, dask[dataframe,distributed]
# and joblib come from PyPI into target/py-venv.
set -euo pipefail
cd "$(dirname "$0")/.."
root=$(pwd)
python=${PYTHON:-python3}

# prt-capi's C example runs under valgrind (crates/prt-capi/tests/c_example.rs)
command -v valgrind >/dev/null || { apt-get update -qq && apt-get install -y -qq valgrind; }

echo "== cargo test --workspace"
cargo test --workspace --locked

echo "== cargo clippy (warnings are errors)"
cargo clippy --workspace --all-targets --locked --quiet -- -D warnings

echo "== cargo doc (broken links in the docs are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --workspace --no-deps --locked --quiet

echo "== Python: build the wheel into a fresh virtual environment"
venv="$root/target/py-venv"
rm -rf "$venv" "$root/target/wheels"
"$python" -m venv "$venv"
"$venv/bin/python" -m pip install --quiet --upgrade pip
"$venv/bin/python" -m pip install --quiet "maturin>=1.5,<2" numpy pytest mypy mcap matplotlib libsumo==1.28.0 eclipse-sumo==1.28.0 \
  pandas pyarrow "dask[dataframe,distributed]==2026.8.*" joblib
"$venv/bin/maturin" build --release --locked --out "$root/target/wheels" --interpreter "$venv/bin/python"
"$venv/bin/python" -m pip install --quiet --no-deps --force-reinstall "$root"/target/wheels/prt_energy-*.whl

echo "== pytest python/tests"
# run from outside the checkout so the installed wheel, not python/prt_energy, is imported
cd "$root/target"
PRT_ENERGY_BIN="$root/target/debug/prt-energy" "$venv/bin/python" -m pytest "$root/python/tests" -q -p no:cacheprovider
