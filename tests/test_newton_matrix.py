"""The implicit integrator keeps its Newton matrix across steps, also with the dilatation
moments, whose stiffness it applies from each step's state by the Woodbury identity
(src/integrator/low_rank.rs): through the FMU, the paper's lateral scene forms the matrix
again at few of its steps (`solver.factorizations` against `solver.steps`).

Measured (docs/decisions.md, 2026-12-18 night): the default 23 factorizations in 400 steps;
k_d = 2.2e9 with an undamped wall 30 in 400 on the default mesh. Without the Woodbury solve
(the moments' stiffness in the kept matrix) it was formed again at nearly every step (395 in
471 with the damped wall), because the moments' directions turn with the liquid.
"""

import pytest

import tankslosh

#: The largest share of steps that may form the matrix again (a fifth of the steps; measured
#: 0.06-0.08).
MAX_SHARE = 0.2


@pytest.mark.parametrize("mesh", [(1, 3, 2), (2, 3, 2)], ids=["dense 1x3x2", "band 2x3x2"])
@pytest.mark.parametrize("kd", [0.0, 2.2e9], ids=["default", "dilatation moments"])
def test_the_newton_matrix_is_kept_across_steps(fmu_path, kd, mesh):
    sc = tankslosh.scene("lateral")
    params = {"liquid.dilatationModulus": kd,
              "mesh.nx": mesh[0], "mesh.ny": mesh[1], "mesh.nz": mesh[2]}
    res = tankslosh.run_scene(fmu_path, sc, params,
                              output=["solver.steps", "solver.factorizations", "force.y"])
    steps, factorizations = int(res["solver.steps"][-1]), int(res["solver.factorizations"][-1])
    assert steps >= 400
    assert 0 < factorizations < MAX_SHARE * steps, (
        f"k_d {kd:g}, mesh {mesh}: {factorizations} factorizations in {steps} steps")
