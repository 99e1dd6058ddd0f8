#!/usr/bin/env bash
# Builds the release library and packages it as TankSlosh.fmu; prints the FMU's path.
# Runs from any directory; honours CARGO_TARGET_DIR (the FMU is written to
# ${CARGO_TARGET_DIR:-target}/fmu/TankSlosh.fmu).
set -euo pipefail

crate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$crate_dir"

cargo build --release --lib
fmu_path="$(cargo run --release --quiet --bin package-fmu)"
echo "$fmu_path"
