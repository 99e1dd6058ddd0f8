#!/usr/bin/env bash
# Installs what the win64 binary of the FMU needs, when it is missing:
#   - rustup's x86_64-pc-windows-gnu target (the Rust standard library for Windows);
#   - Debian's mingw-w64 cross compiler and binutils (the linker rustc calls for that target,
#     x86_64-w64-mingw32-gcc, and x86_64-w64-mingw32-objdump);
#   - with --wine also Debian's wine64 (runs the test master of scripts/win64_check.sh).
# Does nothing when everything is there. Installing Debian packages needs root (CI runs as
# root); otherwise it stops and names the packages to install.
set -euo pipefail

want_wine=0
for arg in "$@"; do
    case "$arg" in
        --wine) want_wine=1 ;;
        *) echo "usage: $0 [--wine]" >&2; exit 2 ;;
    esac
done

target=x86_64-pc-windows-gnu
if ! rustup target list --installed | grep -qx "$target"; then
    rustup target add "$target"
fi

# Debian's wine64 puts its loader here and not on PATH (the `wine` wrapper is another package)
WINE64=/usr/lib/wine/wine64
packages=()
command -v x86_64-w64-mingw32-gcc >/dev/null || packages+=(gcc-mingw-w64-x86-64-win32)
command -v x86_64-w64-mingw32-objdump >/dev/null || packages+=(binutils-mingw-w64-x86-64)
if [[ $want_wine -eq 1 ]] && [[ ! -x $WINE64 ]]; then
    packages+=(wine64)
fi
if [[ ${#packages[@]} -gt 0 ]]; then
    if [[ $(id -u) -ne 0 ]]; then
        echo "install_windows_tools: missing ${packages[*]}: install them (apt-get install" \
            "${packages[*]}) or run this script as root" >&2
        exit 1
    fi
    export DEBIAN_FRONTEND=noninteractive
    apt-get update -qq
    apt-get install -y -qq --no-install-recommends "${packages[@]}" >/dev/null
fi
