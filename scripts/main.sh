#!/usr/bin/env bash
# The main job (README: "Main job"): sets up the Python environment, builds the FMU and runs the
# paper's two scenes through it, printing a summary and writing CSV and PNG files under out/.
# Arguments are passed to tankslosh-main (tankslosh.main) (e.g. --param mesh.nx=4, --scene lateral).
set -euo pipefail
ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$ROOT"

bash scripts/setup_env.sh
bash scripts/build_fmu.sh
exec .venv/bin/tankslosh-main "$@"
