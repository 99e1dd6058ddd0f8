#!/usr/bin/env bash
# The whole test suite (README: "Tests"; .ci/run runs exactly this): the formatting, lint and
# documentation gates, the Python environment,
# the release build and the FMU (linux64 and win64), every Rust test, the leak check, the win64
# binary under wine64, then the Python (fmpy) tests against the built FMU. Stops at the first
# failing stage and exits non-zero; pytest collecting no test (exit code 5) counts as a failure.
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

START=$SECONDS
stage() { printf '\n=== %s (%ds elapsed)\n' "$*" "$((SECONDS - START))"; }

stage "format, lint and API docs (cargo fmt --check, cargo clippy, cargo doc; warnings are errors)"
# rustup's default profile has rustfmt and clippy; a minimal toolchain gets them here.
for component in rustfmt clippy; do
    tool=$([[ $component == rustfmt ]] && echo fmt || echo clippy)
    if ! cargo "$tool" --version >/dev/null 2>&1; then
        rustup component add "$component"
    fi
done
cargo fmt --check
cargo clippy --release --all-targets -- -D warnings
RUSTDOCFLAGS="-D warnings" cargo doc --no-deps --quiet

stage "Python environment (scripts/setup_env.sh)"
bash scripts/setup_env.sh

stage "release build and FMU, linux64 and win64 (cargo build --release, scripts/build_fmu.sh)"
cargo build --release
bash scripts/build_fmu.sh

stage "Rust tests (cargo test --release)"
cargo test --release

stage "valgrind: 0 bytes lost (scripts/valgrind_check.sh)"
if command -v valgrind >/dev/null; then
    bash scripts/valgrind_check.sh
else
    echo "test.sh: valgrind is not installed; skipping the leak check" >&2
fi

stage "win64 binary: exports, and the lateral scene under wine64 against linux64 (scripts/win64_check.sh)"
bash scripts/win64_check.sh

stage "Python tests (pytest tests/)"
status=0
.venv/bin/python -m pytest tests/ -q --durations=10 || status=$?
if [[ $status -eq 5 ]]; then
    echo "test.sh: pytest collected no tests: that is a failure" >&2
    exit 1
elif [[ $status -ne 0 ]]; then
    echo "test.sh: pytest failed (exit code $status)" >&2
    exit "$status"
fi

stage "all tests passed"
