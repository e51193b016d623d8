#!/usr/bin/env bash
# The whole test suite: every Rust test of the workspace (unit, integration,
# CLI, doc tests). Run from anywhere; exits non-zero on any failure.
set -euo pipefail
cd "$(dirname "$0")/.."

echo "== cargo test --workspace"
cargo test --workspace --locked
