#!/usr/bin/env bash
# Builds the FMU (scripts/build_fmu.sh) and the C master benches/fmu_driver.c, and extracts
# the FMU's binaries/linux64/TankSlosh.so next to it: prints the driver's command line
# (driver, library, GUID), ready to run (arguments: runs, stop time, step; see the driver).
# Honours CARGO_TARGET_DIR.
set -euo pipefail

crate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$crate_dir"
target="${CARGO_TARGET_DIR:-target}"
case "$target" in /*) ;; *) target="$crate_dir/$target" ;; esac

fmu="$(bash scripts/build_fmu.sh | tail -1)"
out="$target/fmu_driver"
mkdir -p "$out"
unzip -o -q "$fmu" binaries/linux64/TankSlosh.so -d "$out"
cc -O2 -Wall -Iscripts -o "$out/fmu_driver" benches/fmu_driver.c -ldl -lm
guid="$(grep -o 'guid="[^"]*"' modelDescription/modelDescription.xml | head -1 | cut -d'"' -f2)"
echo "$out/fmu_driver $out/binaries/linux64/TankSlosh.so $guid"
