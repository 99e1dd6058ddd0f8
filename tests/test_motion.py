"""Every motion law of tankslosh.motion: its velocity and acceleration against finite
differences of its pose (no FMU needed).

Translations: v = dp/dt and a = d²p/dt² by central differences of the position. Rotations:
the angular velocity from the rotation matrix, skew(ω) = Ȧ Aᵀ with Ȧ by central differences
of A(t) = R_z(yaw) R_y(pitch) R_x(roll) (independent of the Euler-rate formula the library
uses), and the angular acceleration by central differences of that ω. Times avoid the kinks
of piecewise laws (ramp ends, the stop of the braking law) by more than the difference step.
"""

import numpy as np
import pytest

from tankslosh import motion

H = 1e-4  # [s] finite-difference step
#: A smaller step for the rotations of the track irregularity: its shortest wavelength (3 m at
#: 30 m/s, 63 rad/s) makes the O((H ω)²) truncation of H = 1e-4 larger than the tolerance.
H_ROTATION = {"irregularity": 2e-5, "mixed": 2e-5}
TIMES = np.linspace(0.013, 5.87, 53)


def laws():
    """(name, scene) for every law of the library, with rotations where it has them."""
    return [
        ("lateral", motion.scene("lateral")),
        ("longitudinal", motion.scene("longitudinal")),
        ("harmonic roll", motion.harmonic_scene("roll", "tank.roll", 0.05, 0.7, 6.0)),
        ("rest", motion.at_rest(6.0)),
        ("displacement step", motion.displacement_step("tank.y", 0.02, 1.0, 6.0, t0=0.5)),
        ("acceleration ramp", motion.acceleration_ramp("tank.x", -1.5, 2.0, 6.0, speed=20.0)),
        ("pulse", motion.pulse("tank.x", 3.0, 0.4, 1.0, 6.0, speed=5.0)),
        ("with velocity", motion.with_velocity(motion.scene("lateral"), "tank.x", 12.0)),
        ("random", motion.random_motion(3, 6.0)),
        ("braking, stop and hold", motion.braking(decel=2.0, speed=6.0, ramp=1.0, stop_time=6.0)),
        ("buffing", motion.buffing(delta_v=1.0, duration=0.3, t0=0.5, speed=2.0)),
        ("curve entry with cant", motion.curve_entry(speed=25.0, radius=300.0, cant=0.15, transition=3.0, t0=0.5)),
        ("curve entry to the right", motion.curve_entry(speed=15.0, radius=200.0, cant=0.1, transition=2.0,
                                                        t0=0.3, left=False)),
        ("track irregularity", motion.track_irregularity(seed=4, speed=30.0, quality="high")),
        ("mixed: braking in a canted curve over irregularity", short_mixed()),
    ]


def short_mixed():
    """The mixed scene compressed into the times of TIMES: the curve at 0.5–2.5 s, braking from
    3 s to the stop at 5.5 s (4 m/s, 2 m/s² after a 1 s ramp), irregularity of 1–15 Hz."""
    return motion.mixed_scene(speed=4.0, curve_at=0.5, transition=2.0, radius=40.0, cant=0.1, brake_at=3.0,
                              decel=2.0, ramp=1.0, stop_time=6.0)


def kinks(sc):
    """Times where a law is not smooth (piecewise definitions), to keep away from."""
    name = sc.name
    if name == "braking":
        return [0.0, 1.0, 0.5 + 6.0 / 2.0]
    if name == "curve":
        return [0.3, 0.5, 2.3, 3.5]
    if name == "mixed":
        return [0.5, 2.5, 3.0, 4.0, 5.5]
    if name.startswith("step"):
        return [0.5, 1.5]
    if name.startswith("ramp"):
        return [2.0]
    if name.startswith("pulse") or name == "buffing":
        return [0.5, 0.8, 1.0, 1.4]
    return []


def rotation(pose):
    return motion.euler_matrix(pose[3], pose[4], pose[5])


def fd_omega(sc, t, h):
    """World angular velocity (3, n) from skew(ω) = Ȧ Aᵀ, Ȧ by central differences."""
    A = rotation(sc.pose(t))
    dA = (rotation(sc.pose(t + h)) - rotation(sc.pose(t - h))) / (2 * h)
    W = np.einsum("nij,nkj->nik", dA, A)
    return np.stack([W[:, 2, 1], W[:, 0, 2], W[:, 1, 0]])


@pytest.mark.parametrize("name,sc", laws(), ids=[n for n, _ in laws()])
def test_velocity_and_acceleration_are_derivatives_of_the_pose(name, sc):
    t = np.array([x for x in TIMES if all(abs(x - k) > 3 * H for k in kinks(sc))])
    pose, vel, acc = sc.evaluate(t)
    assert pose.shape == vel.shape == acc.shape == (6, t.size)
    p_plus, p_minus = sc.pose(t + H)[:3], sc.pose(t - H)[:3]
    v_fd = (p_plus - p_minus) / (2 * H)
    a_fd = (p_plus - 2 * pose[:3] + p_minus) / H ** 2
    scale_v = max(1.0, np.max(np.abs(vel[:3])))
    scale_a = max(0.1, np.max(np.abs(acc[:3])))
    np.testing.assert_allclose(vel[:3], v_fd, rtol=0, atol=1e-6 * scale_v, err_msg=f"{name}: velocity")
    np.testing.assert_allclose(acc[:3], a_fd, rtol=0, atol=2e-3 * scale_a, err_msg=f"{name}: acceleration")
    h = H_ROTATION.get(sc.name, H)
    w_fd = fd_omega(sc, t, h)
    alpha_fd = (fd_omega(sc, t + h, h) - fd_omega(sc, t - h, h)) / (2 * h)
    scale_w = max(1e-3, np.max(np.abs(vel[3:])))
    scale_alpha = max(1e-3, np.max(np.abs(acc[3:])))
    np.testing.assert_allclose(vel[3:], w_fd, rtol=0, atol=1e-6 * scale_w, err_msg=f"{name}: angular velocity")
    np.testing.assert_allclose(acc[3:], alpha_fd, rtol=0, atol=1e-3 * scale_alpha,
                               err_msg=f"{name}: angular acceleration")


def test_braking_stops_and_holds():
    sc = motion.braking(decel=2.0, speed=6.0, ramp=1.0, stop_time=8.0)
    t_stop = 0.5 + 6.0 / 2.0
    t = np.array([t_stop - 0.5, t_stop + 0.01, 7.5])
    pose, vel, acc = sc.evaluate(t)
    assert vel[0, 0] > 0.9 and acc[0, 0] == pytest.approx(-2.0)
    assert vel[0, 1] == 0.0 and vel[0, 2] == 0.0 and acc[0, 2] == 0.0
    assert pose[0, 1] == pose[0, 2]  # standing still where it stopped
    tail = t_stop - 1.0  # held deceleration after the 1 s ramp
    assert pose[0, 1] == pytest.approx(6.0 * t_stop - 2.0 * (1.0 ** 2 * 0.15 + 1.0 * 0.5 * tail + 0.5 * tail ** 2), rel=1e-12)
    # the stop during the ramp (bisection branch): the speed reaches zero there
    short = motion.stopping_time(2.0, 0.5, 1.0)
    assert 0.0 < short < 1.0
    assert motion.braking(decel=2.0, speed=0.5, ramp=1.0).velocity(short - 1e-9)[0, 0] == pytest.approx(0.0, abs=1e-8)


def test_curve_reaches_radius_cant_and_uncompensated_acceleration():
    V, R, cant = 25.0, 300.0, 0.15
    sc = motion.curve_entry(speed=V, radius=R, cant=cant, transition=3.0, t0=0.5, stop_time=10.0)
    t = np.array([8.0])
    pose, vel, acc = sc.evaluate(t)
    phi = -np.arcsin(cant / motion.CONTACT_SPACING)
    assert pose[3, 0] == pytest.approx(phi)
    assert vel[5, 0] == pytest.approx(V / R)
    # the tank origin, rolled inwards by h |sin φ|, circles at R_o = R − h |sin φ| with V/R:
    # centripetal (V/R)² R_o; in the car frame the lateral specific force is that times cos φ
    # plus gravity's component g sin φ (φ < 0: the uncompensated part of V²/R)
    r_o = R - 2.4 * abs(np.sin(phi))
    A = motion.euler_matrix(pose[3], pose[4], pose[5])[0]
    a_car = A.T @ (acc[:3, 0] - np.array([0.0, 0.0, -motion.G_STD]))
    assert a_car[1] == pytest.approx((V / R) ** 2 * r_o * np.cos(phi) + motion.G_STD * np.sin(phi), rel=1e-9)
    assert np.hypot(vel[0, 0], vel[1, 0]) == pytest.approx(V * r_o / R, rel=1e-9)


def test_track_irregularity_matches_its_spectrum_and_seed():
    om, amp, ph = motion.irregularity_components(1, "low", "vertical", (3.0, 120.0), 400)
    d_om = om[1] - om[0]
    variance = np.sum(amp ** 2) / 2
    expected = np.sum(motion.track_psd(om, "low", "vertical")) * d_om
    assert variance == pytest.approx(expected, rel=1e-12)
    a = motion.track_irregularity(seed=5).pose(np.linspace(0, 10, 101))
    b = motion.track_irregularity(seed=5).pose(np.linspace(0, 10, 101))
    c = motion.track_irregularity(seed=6).pose(np.linspace(0, 10, 101))
    assert np.array_equal(a, b) and not np.array_equal(a, c)
    assert np.all(a[:, 0] == np.zeros(6))  # starts at the origin
    assert 1e-4 < np.std(a[1]) < 2e-2  # lateral: millimetres, as on real track


def test_custom_law_and_factories():
    law = motion.custom(lambda t: np.vstack([t ** 2, np.zeros((5, t.size))]),
                        lambda t: np.vstack([2 * t, np.zeros((5, t.size))]),
                        lambda t: np.vstack([np.full(t.size, 2.0), np.zeros((5, t.size))]))
    sc = motion.Scene("mine", 1.0, 0.01, law)
    assert sc.inputs_at(0.5)["tank.x"] == 0.25 and sc.inputs_at(0.5)["tank.vx"] == 1.0
    assert sc.acceleration(0.3)[0, 0] == 2.0
    for name, factory in motion.FACTORIES.items():
        assert isinstance(motion.make(name, **({"channel": "tank.x", "accel": 1.0, "ramp": 1.0, "stop_time": 2.0}
                                               if name == "ramp" else
                                               {"channel": "tank.x", "distance": 0.1, "duration": 1.0, "stop_time": 2.0}
                                               if name == "step" else
                                               {"channel": "tank.x", "peak": 1.0, "duration": 1.0, "t0": 0.0, "stop_time": 2.0}
                                               if name == "pulse" else
                                               {"stop_time": 2.0})), motion.Scene), name


def _assert_same_motion(a, b, t, what, channels=range(6)):
    for label, x, y in zip(("pose", "velocity", "acceleration"), a.evaluate(t), b.evaluate(t)):
        for k in channels:
            scale = max(1.0, np.max(np.abs(y[k])))
            np.testing.assert_allclose(x[k], y[k], rtol=0, atol=1e-11 * scale, err_msg=f"{what}: {label} {k}")


def test_track_run_reduces_to_each_law_it_composes():
    t = np.linspace(0.0, 12.0, 241)
    # braking through the curve: the heading turns at the current speed times the curvature
    # (ψ̇ = ṡ / R in the full curve, ψ̈ = s̈ / R), the roll stays the cant's
    path = motion.braking_path(1.0, 8.0, 2.0, 4.0)[0]
    run = motion.track_run(path, 12.0, radius=60.0, cant=0.12, curve_start=2.0, transition=10.0)
    pose, vel, acc = run.evaluate(t)
    full = t > 2.0
    s, v, a = path(t)
    np.testing.assert_allclose(vel[5, full], v[full] / 60.0, rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(acc[5, full], a[full] / 60.0, rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(pose[3, full], -np.arcsin(0.12 / motion.CONTACT_SPACING), rtol=1e-12)
    # braking on straight, level track: the braking law along x, nothing else
    brake = motion.braking(decel=1.0, speed=8.0, ramp=2.0, t0=1.0, stop_time=12.0)
    run = motion.track_run(motion.braking_path(1.0, 8.0, 2.0, 1.0)[0], 12.0)
    _assert_same_motion(run, brake, t, "braking")
    # a uniform speed over vertical irregularity: the vertical part of track_irregularity
    irr = motion.track_irregularity(seed=3, speed=20.0, lateral=False, wavelengths=(1.5, 30.0), stop_time=12.0)
    run = motion.track_run(motion._uniform(20.0), 12.0, irregularity_seed=3, wavelengths=(1.5, 30.0))
    _assert_same_motion(run, irr, t, "irregularity")


def test_mixed_scene_brakes_in_the_canted_curve_over_irregularity():
    sc = motion.mixed_scene()
    assert sc.stop_time == 60.0 and sc.name == "mixed" and motion.make("mixed").title == sc.title
    t = np.arange(0.0, 60.0 + 1e-9, 0.01)
    pose, vel, acc = sc.evaluate(t)
    phi = -np.arcsin(0.15 / motion.CONTACT_SPACING)
    # in the full curve at 20 m/s (6-12 s): the roll of the cant, and in the car frame the lateral
    # specific force of curve_entry's closed form (V/R)² R_o cos φ + g sin φ (R_o = R - h |sin φ|:
    # 0.79 m/s², the uncompensated V²/R - g cant / 1.5 m less the roll's lever arm), on which the
    # irregularity's vertical acceleration a_z adds a_z sin φ
    full = (t > 7.0) & (t < 11.5)
    assert np.allclose(pose[3, full], phi, rtol=1e-12)
    A = motion.euler_matrix(pose[3], pose[4], pose[5])
    f_car = np.einsum("nji,jn->in", A, acc[:3] - np.array([[0.0], [0.0], [-motion.G_STD]]))
    r_o = 225.0 - 2.4 * abs(np.sin(phi))
    lateral = (20.0 / 225.0) ** 2 * r_o * np.cos(phi) + motion.G_STD * np.sin(phi)
    assert abs(lateral - (20.0 ** 2 / 225.0 - motion.G_STD * 0.1)) < 0.02
    np.testing.assert_allclose(f_car[1, full], lateral + acc[2, full] * np.sin(phi), atol=2e-3)
    # braking at 1 m/s² from 12 s (2 s ramp): at rest from 12 + 1 + 20 = 33 s, held in the curve
    t_stop = 12.0 + 1.0 + 20.0
    held = t > t_stop + 1e-6
    assert np.all(vel[:, held] == 0.0) and np.all(acc[:, held] == 0.0)
    assert np.all(pose[:, held] == pose[:, held][:, :1])
    braking = (t > 15.0) & (t < 32.0)
    assert np.allclose(f_car[0, braking], -1.0, atol=0.02)
    # vertical irregularity of a few mm while the car moves; 1-15 Hz at 20 m/s (its wavelengths
    # 20/15 ... 20 m), deterministic from the seed
    moving = t < 12.0
    assert 1e-3 < np.std(pose[2, moving]) < 1e-2
    omega, amp, _ = motion.irregularity_components(3, "low", "vertical", (20.0 / 15.0, 20.0), 400)
    assert 20.0 * omega.min() / (2 * np.pi) > 1.0 - 1e-9 and 20.0 * omega.max() / (2 * np.pi) < 15.0 + 1e-9
    assert np.array_equal(motion.mixed_scene().pose(t[:500]), pose[:, :500])
    assert not np.array_equal(motion.mixed_scene(seed=2).pose(t[:500]), pose[:, :500])
