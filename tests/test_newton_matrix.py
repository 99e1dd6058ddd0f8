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


def test_predicted_convergence_spares_evaluations_within_the_newton_error(fmu_path):
    """A step accepted when the observed contraction predicts its corrected iterate within the
    tolerance (`solver.predictedConvergence`, the default) takes fewer Newton iterations than
    evaluating every accepted iterate (measured through fmpy: 1081 against 1387 in the lateral
    scene), and its force stays within the Newton error of the evaluated run (measured: 0.26 %
    RMS of force.y, against 3.9 % between the 10 ms and the 1 ms run; the centroid 8e-5 of its
    swing).
    """
    import numpy as np

    sc = tankslosh.scene("lateral")
    out = ["solver.newtonIterations", "force.y", "centroid.y"]
    runs = {flag: tankslosh.run_scene(fmu_path, sc, {"solver.predictedConvergence": flag}, output=out)
            for flag in (True, False)}
    predicted, evaluated = runs[True], runs[False]
    n_pred, n_eval = (int(r["solver.newtonIterations"][-1]) for r in (predicted, evaluated))
    assert n_pred < 0.85 * n_eval, f"{n_pred} Newton iterations against {n_eval}"
    fy, ref = np.asarray(predicted["force.y"]), np.asarray(evaluated["force.y"])
    difference = np.sqrt(np.mean((fy - ref) ** 2)) / np.sqrt(np.mean(ref ** 2))
    assert difference < 0.01, f"force.y {difference:.2%} RMS from the evaluated run"
    cy, cref = np.asarray(predicted["centroid.y"]), np.asarray(evaluated["centroid.y"])
    assert np.abs(cy - cref).max() < 1e-3 * np.ptp(cref)
