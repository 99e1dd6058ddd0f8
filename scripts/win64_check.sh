#!/usr/bin/env bash
# The win64 binary of the FMU, checked on Linux (README "Windows"):
#   1. binaries/win64/TankSlosh.dll of the built FMU exports exactly the 34 FMI 2.0
#      co-simulation functions and imports only DLLs that Windows itself has;
#   2. a small C master (scripts/scene_master.c) runs the paper's lateral scene twice: built for
#      Linux against binaries/linux64/TankSlosh.so, and built with mingw-w64 against the DLL
#      under Debian's wine64 (headless: WINEDEBUG=-all, a private WINEPREFIX under the target
#      dir), and every output of the two runs must agree (tolerance below).
# Installs what it needs with scripts/install_windows_tools.sh --wine; builds the FMU with
# scripts/build_fmu.sh when it is missing. Honours CARGO_TARGET_DIR. Writes its files to
# <target dir>/win64_check/.
#
# Tolerance: the two binaries are the same Rust code compiled by the same LLVM for the same
# x86-64 baseline (SSE2, no FMA), so their arithmetic is the same; what differs is the C
# runtime's math functions (sin, cos, exp, pow, ...: glibc's libm on Linux, msvcrt/Wine's on
# Windows), which may round differently in the last bit. How far such a last-bit difference
# carries through the scene is measured here: the Linux master twice more, with every input
# moved one ulp up and one ulp down (--perturb=up|down); "spread" is the largest difference of
# an output between those runs and the plain one. Each output must agree within
#     |linux - wine| <= 10 * spread + 1e-9 * (largest |linux| of that output over the run),
# i.e. the wine run may differ from the Linux run as much as ten one-ulp perturbations would
# (the model amplifies last bits: contact, adaptive sub-steps, Newton stopping), and outputs
# that one ulp leaves bit-identical get a floor of 1e-9 of their scale.
set -euo pipefail

crate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$crate_dir"
target="${CARGO_TARGET_DIR:-target}"
case "$target" in /*) ;; *) target="$crate_dir/$target" ;; esac
work="$target/win64_check"
WINE64=/usr/lib/wine/wine64

bash scripts/install_windows_tools.sh --wine
fmu="$target/fmu/TankSlosh.fmu"
[[ -f $fmu ]] || bash scripts/build_fmu.sh >/dev/null

rm -rf "$work/fmu"
mkdir -p "$work/fmu"
python3 -m zipfile -e "$fmu" "$work/fmu"
dll="$work/fmu/binaries/win64/TankSlosh.dll"
so="$work/fmu/binaries/linux64/TankSlosh.so"
[[ -f $dll ]] || { echo "win64_check: $fmu has no binaries/win64/TankSlosh.dll" >&2; exit 1; }

# --- 1. exports and imports -------------------------------------------------------------------
x86_64-w64-mingw32-objdump -p "$dll" >"$work/objdump.txt"
exports="$(sed -n '/\[Ordinal\/Name Pointer\] Table/,/^$/p' "$work/objdump.txt" | grep -o "\[ *[0-9]*\] .*" | sed "s/^\[ *[0-9]*\] //" | sort)"
n_exports="$(grep -c . <<<"$exports")"
n_fmi="$(grep -c '^fmi2' <<<"$exports")"
echo "win64_check: TankSlosh.dll exports $n_exports functions, $n_fmi of them fmi2*"
if [[ $n_exports -ne 34 || $n_fmi -ne 34 ]]; then
    echo "win64_check: FAILED: expected exactly the 34 FMI 2.0 co-simulation functions" >&2
    exit 1
fi
imports="$(grep 'DLL Name:' "$work/objdump.txt" | awk '{print $3}' | sort -f | tr '\n' ' ')"
echo "win64_check: TankSlosh.dll imports $imports"
# no MinGW runtime DLLs (libgcc_s_seh-1, libwinpthread-1, libstdc++-6): they are not on Windows
if grep -Eiq 'libgcc|libwinpthread|libstdc' <<<"$imports"; then
    echo "win64_check: FAILED: the DLL needs a MinGW runtime DLL" >&2
    exit 1
fi

# --- 2. the lateral scene, Linux and wine64 ---------------------------------------------------
description="$work/fmu/modelDescription.xml"
# GUID, the value references of the scene's inputs and of every Real output (in the order of
# the model description), as "name valueReference" lines
mapfile -t variables < <(python3 - "$description" <<'PY'
import sys
import xml.etree.ElementTree as ET

root = ET.parse(sys.argv[1]).getroot()
print("guid", root.get("guid"))
for v in root.iter("ScalarVariable"):
    wanted = v.get("name") in ("tank.y", "tank.vy", "motion.velocityInputs")
    if wanted or (v.get("causality") == "output" and v.find("Real") is not None):
        print("output" if not wanted else "input", v.get("name"), v.get("valueReference"))
PY
)
declare -A vr
output_names=()
output_vrs=()
for line in "${variables[@]}"; do
    read -r kind name value <<<"$line"
    case "$kind" in
        guid) guid="$name" ;;
        input) vr[$name]="$value" ;;
        output) output_names+=("$name"); output_vrs+=("$value") ;;
    esac
done
args=("$guid" "${vr[tank.y]}" "${vr[tank.vy]}" "${vr[motion.velocityInputs]}" "${output_vrs[@]}")

cc -O2 -Wall -o "$work/scene_master" scripts/scene_master.c -ldl -lm
x86_64-w64-mingw32-gcc -O2 -Wall -o "$work/scene_master.exe" scripts/scene_master.c
x86_64-w64-mingw32-gcc -O2 -Wall -shared -o "$work/bcryptprimitives.dll" \
    scripts/bcryptprimitives_stub.c -ladvapi32

header="time,tank.y,tank.vy$(printf ',%s' "${output_names[@]}")"
run_linux() { { echo "$header"; "$work/scene_master" "$so" "${args[@]}" "$@"; } >"$work/$out"; }
out=linux.csv run_linux
out=linux_up.csv run_linux --perturb=up
out=linux_down.csv run_linux --perturb=down

export WINEPREFIX="$work/wineprefix" WINEDEBUG=-all WINEDLLOVERRIDES="mscoree,mshtml="
unset DISPLAY WAYLAND_DISPLAY
wine_start=$SECONDS
# Windows-style path of the DLL on wine's Z: drive (the whole Unix file system)
dll_windows="Z:${dll//\//\\}"
# msvcrt writes CR LF to a file: dropped for the comparison
{ echo "$header"; "$WINE64" "$work/scene_master.exe" "$dll_windows" "${args[@]}" | tr -d '\r'; } >"$work/wine.csv"
# the wine server of this private prefix would linger a few seconds: stopped now
/usr/lib/wine/wineserver64 -k || true
echo "win64_check: wine64 run (with wine's start and, the first time, its prefix) took $((SECONDS - wine_start)) s"

# per output: scale = max |linux|, diff = max |linux - wine|, spread = max |linux - perturbed|
awk -F, -v report="$work/comparison.txt" '
    function abs(x) { return x < 0 ? -x : x }
    FNR == 1 { file++; if (file == 1) for (i = 1; i <= NF; i++) name[i] = $i; next }
    { rows[file]++; r = rows[file]; cols = NF; for (i = 1; i <= NF; i++) v[file, r, i] = $i }
    END {
        n = rows[1]
        if (n < 2 || rows[2] != n || rows[3] != n || rows[4] != n) {
            print "win64_check: row counts differ: linux " n ", wine " rows[2] ", perturbed " rows[3] ", " rows[4]
            exit 1
        }
        bad = 0; worst = 0; worst_ratio = 0; identical = 0
        printf "%-24s %11s %11s %11s %11s %7s %s\n", "output", "scale", "|lin-wine|", "spread", "tolerance", "/spread", "ok" > report
        for (i = 2; i <= cols; i++) {
            scale = 0; diff = 0; spread = 0
            for (r = 1; r <= n; r++) {
                a = v[1, r, i]
                if (abs(a) > scale) scale = abs(a)
                if (abs(a - v[2, r, i]) > diff) diff = abs(a - v[2, r, i])
                for (f = 3; f <= 4; f++) if (abs(a - v[f, r, i]) > spread) spread = abs(a - v[f, r, i])
            }
            tol = 10 * spread + 1e-9 * scale
            ok = diff <= tol
            if (!ok) bad++
            if (diff == 0) identical++
            rel = scale > 0 ? diff / scale : 0
            if (rel > worst) { worst = rel; worst_name = name[i] }
            ratio = spread > 0 ? diff / spread : 0
            if (ratio > worst_ratio) { worst_ratio = ratio; ratio_name = name[i] }
            printf "%-24s %11.4g %11.4g %11.4g %11.4g %7.3g %s\n", name[i], scale, diff, spread, tol, ratio, ok ? "yes" : "NO" >> report
        }
        printf "win64_check: %d rows x %d columns; %d columns bit-identical to the Linux run\n", n, cols - 1, identical
        printf "win64_check: largest |linux - wine| / scale %.3g (%s); largest |linux - wine| / spread %.3g (%s), tolerance 10\n", worst, worst_name, worst_ratio, ratio_name
        exit bad ? 1 : 0
    }' "$work/linux.csv" "$work/wine.csv" "$work/linux_up.csv" "$work/linux_down.csv" || {
    cat "$work/comparison.txt"
    echo "win64_check: FAILED: the wine64 run differs from the Linux run beyond the tolerance" >&2
    exit 1
}
cat "$work/comparison.txt"
echo "win64_check: OK ($work)"
