"""Writes tests/reference/potential_flow_modes.json: the linear potential-flow sloshing modes
(frequencies, mass fractions, pendulum lengths) of the tank R = 1.4 m, L = 12 m at the fills
h/D = 0.3, 0.5, 0.7, 0.8, 0.95, lateral and longitudinal, from python/tankslosh/
potential_flow.py; tests/test_potential_flow.py checks that the file matches the solver.

    PYTHONPATH=python/tankslosh .venv/bin/python scripts/potential_flow_table.py [--print]

--print also prints the table of the first modes.
"""

import argparse
import json
import os
import re

try:
    from tankslosh import potential_flow as pf
except ImportError:
    import potential_flow as pf

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
OUT = os.path.join(ROOT, "tests", "reference", "potential_flow_modes.json")


def _rounded(obj):
    """Floats to 12 significant digits (the solver's discretisation error is far larger)."""
    if isinstance(obj, float):
        return float(f"{obj:.12g}")
    if isinstance(obj, list):
        return [_rounded(x) for x in obj]
    if isinstance(obj, dict):
        return {k: _rounded(v) for k, v in obj.items()}
    return obj


def _dumps(table) -> str:
    """Indented JSON with each list of numbers on one line."""
    text = json.dumps(_rounded(table), indent=1)
    return re.sub(r"\[\s+([-+0-9.eE,\s]*?)\s+\]",
                  lambda m: "[" + " ".join(m.group(1).split()) + "]", text)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--print", action="store_true", help="print the first modes")
    parser.add_argument("--out", default=OUT, help="output file (default: %(default)s)")
    args = parser.parse_args()
    table = pf.mode_table(pf.TABLE_FILLS, pf.RADIUS, pf.LENGTH)
    table["source"] = ("linear potential flow, isoparametric P2 FEM of the cross-section "
                       "condensed on the free surface (python/tankslosh/potential_flow.py)")
    with open(args.out, "w") as fh:
        fh.write(_dumps(table) + "\n")
    if args.print:
        for row in table["fills"]:
            for direction in ("lateral", "longitudinal"):
                d = row[direction]
                first = ", ".join(f"{f:.4f} Hz/{m:.5f}"
                                  for f, m in zip(d["freq_hz"][:4], d["mass_fraction"][:4]))
                print(f"h/D {row['fill']:.2f} {direction:12s} {len(d['freq_hz']):3d} modes, "
                      f"sum mu {d['sum_mass_fraction']:.5f} (all {d['total_mass_fraction']:.5f}"
                      f", left out {d['truncation']:.1e}): {first}")
    print(f"wrote {os.path.relpath(args.out, ROOT)}")


if __name__ == "__main__":
    main()
