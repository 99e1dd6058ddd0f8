#!/usr/bin/env bash
# Builds the release library for x86-64 Linux and, cross-compiled with mingw-w64, for 64-bit
# Windows, and packages both as TankSlosh.fmu; prints the FMU's path.
# The Windows tools (rustup's x86_64-pc-windows-gnu target, Debian's mingw-w64) are installed
# by scripts/install_windows_tools.sh when missing (that needs root for apt-get).
# TANKSLOSH_WIN64=0 builds the Linux binary alone (an FMU without binaries/win64).
# Runs from any directory; honours CARGO_TARGET_DIR (the FMU is written to
# ${CARGO_TARGET_DIR:-target}/fmu/TankSlosh.fmu).
set -euo pipefail

crate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$crate_dir"

cargo build --release --lib
package_args=()
if [[ ${TANKSLOSH_WIN64:-1} == 0 ]]; then
    package_args+=(--linux64-only)
else
    bash scripts/install_windows_tools.sh >&2
    # rustc's default linker for this target is x86_64-w64-mingw32-gcc (Debian's mingw-w64).
    # strip=symbols: the COFF symbol table is a quarter of the DLL and no Windows tool needs it
    # (importers unzip the FMU at every run); the exports are a table of their own and stay.
    CARGO_TARGET_X86_64_PC_WINDOWS_GNU_RUSTFLAGS="-C strip=symbols" \
        cargo build --release --lib --target x86_64-pc-windows-gnu
fi
fmu_path="$(cargo run --release --quiet --bin package-fmu -- "${package_args[@]}")"
echo "$fmu_path"
