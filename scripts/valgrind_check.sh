#!/usr/bin/env bash
# Issue 7: a short run of the FMU's shared library under valgrind (memcheck), loaded with
# dlopen by a small C master (scripts/valgrind_driver.c: three instance lives on the 1x1x1 mesh
# through values, steps, FMU states, refusals, a discarded step, reset; refused
# instantiations; dlclose). Fails unless valgrind reports 0 bytes definitely and indirectly
# lost and no memory errors. Honours CARGO_TARGET_DIR. Takes about a minute.
set -euo pipefail

crate_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$crate_dir"
target="${CARGO_TARGET_DIR:-target}"
case "$target" in /*) ;; *) target="$crate_dir/$target" ;; esac

command -v valgrind >/dev/null || { echo "valgrind is not installed" >&2; exit 2; }
cargo build --release --lib --quiet
library="$target/release/libtankslosh.so"
guid="$(grep -o 'guid="[^"]*"' modelDescription/modelDescription.xml | head -1 | cut -d'"' -f2)"
driver="$target/valgrind_driver"
cc -O1 -g -Wall -o "$driver" scripts/valgrind_driver.c -ldl -lm

log="$target/valgrind.log"
status=0
valgrind --leak-check=full --show-leak-kinds=definite,indirect --errors-for-leak-kinds=definite,indirect \
    --error-exitcode=99 --log-file="$log" "$driver" "$library" "$guid" || status=$?
grep -E "definitely lost|indirectly lost|possibly lost|still reachable|ERROR SUMMARY|All heap blocks" "$log" | sed 's/^==[0-9]*== //'
if [ "$status" -ne 0 ]; then
    echo "valgrind_check: FAILED (exit $status); full log: $log" >&2
    exit 1
fi
grep -q "definitely lost: 0 bytes\|All heap blocks were freed" "$log" || { echo "valgrind_check: no leak summary in $log" >&2; exit 1; }
echo "valgrind_check: OK (log: $log)"
