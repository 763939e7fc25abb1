"""The controllers' bindings: each against an independent oracle (finite differences, round
trips, the C++ convention stated in the README), and errors on bad input."""

import numpy as np
import pytest

import armscye


def test_forward_and_inverse_kinematics_round_trip(posture):
    model = armscye.make_arm_model(posture)
    assert model.l_upper == pytest.approx(0.253)
    q = armscye.inverse_kinematics(model, posture)
    back = armscye.forward_kinematics(model, q)
    np.testing.assert_allclose(back.to_array(), posture.to_array(), atol=1e-12)
    assert armscye.elbow_angle(posture) == pytest.approx(np.radians(100), abs=1e-9)


def test_hand_jacobian_matches_finite_differences(posture):
    model = armscye.make_arm_model(posture)
    q = armscye.inverse_kinematics(model, posture) + np.array([0.1, -0.05, 0.2, 0.1])
    J = armscye.hand_jacobian(model, q)
    assert J.shape == (3, 4)
    h = 1e-6
    for j in range(4):
        dq = np.zeros(4)
        dq[j] = h
        fd = (armscye.hand_position(model, q + dq) - armscye.hand_position(model, q - dq)) / (2 * h)
        np.testing.assert_allclose(J[:, j], fd, atol=1e-8)


def test_estimator_tracks_a_hand_that_moves_the_forearm_only(posture):
    # the true arm flexes its elbow; the estimator sees only the hand and must find the elbow
    model = armscye.make_arm_model(posture)
    q0 = armscye.inverse_kinematics(model, posture)
    truth = [armscye.forward_kinematics(model, q0 + np.array([0, 0, 0.3 * k / 200, 0]))
             for k in range(1, 201)]
    hands = np.array([p.p_h for p in truth])
    config = armscye.EstimatorConfig()
    elbows = armscye.estimate(model, config, posture, hands)
    assert elbows.shape == (200, 3)
    # the estimate keeps the hand (feedback) and the segment lengths
    state = armscye.init_estimator(model, posture)
    for p in hands:
        armscye.estimate_step(model, config, state, p)
    np.testing.assert_allclose(state.posture.p_h, hands[-1], atol=1e-4)
    np.testing.assert_allclose(state.posture.p_e, elbows[-1], atol=1e-12)
    assert np.linalg.norm(elbows[-1] - model.p_s) == pytest.approx(model.l_upper, abs=1e-9)
    with pytest.raises(ValueError, match="N x 3"):
        armscye.estimate(model, config, posture, np.zeros((5, 2)))


def test_dressing_coordinate_round_trip_batched(posture):
    frame = armscye.make_dressing_frame(posture, np.array([0.0, 0.0, 1.0]))
    rng = np.random.default_rng(1)
    coords = np.column_stack([rng.uniform(0.05, 0.95, 50), rng.uniform(0.05, 0.15, 50),
                              rng.uniform(-2.5, 2.5, 50)])
    points = armscye.from_dressing_coordinate(frame, coords)
    assert points.shape == (50, 3)
    # x -> (s, l, theta) -> x is exact near the arm (a coordinate need not be unique)
    back = armscye.to_dressing_coordinate(frame, points)
    assert back.shape == (50, 3)
    np.testing.assert_allclose(armscye.from_dressing_coordinate(frame, back), points, atol=1e-9)
    # s = 0 at the hand, 1 at the shoulder, on the curve
    np.testing.assert_allclose(armscye.curve_point(frame, 0.0), posture.p_h, atol=1e-12)
    np.testing.assert_allclose(armscye.curve_point(frame, 1.0), posture.p_s, atol=1e-12)
    with pytest.raises(ValueError):
        armscye.to_dressing_coordinate(frame, np.zeros((3, 4)))


def _state_at(position):
    s = armscye.RobotState()
    T = np.eye(4)
    T[:3, 3] = position
    s.O_T_EE = T.flatten(order="F")
    J = np.zeros((6, 7))
    J[:6, :6] = np.eye(6)
    s.zero_jacobian = J.flatten(order="F")
    s.mass = np.eye(7).flatten(order="F")
    return s


def test_impedance_pulls_towards_the_target():
    config = armscye.CartesianImpedanceConfig()
    config.nullspace_stiffness = 0.0
    config.max_torque_rate = float("inf")
    ctrl = armscye.CartesianImpedanceController(config)
    state = _state_at([0.5, 0.0, 0.4])
    ctrl.set_target(np.array([0.5, 0.0, 0.5]), np.array([0, 0, 0, 1.0]))
    tau = ctrl.update(state, 1e-3)
    # J = I on the first six joints: the task torque is the wrench, -K e = +150 N/m * 0.1 m in z
    assert tau.shape == (7,)
    assert tau[2] == pytest.approx(15.0, rel=1e-9)
    np.testing.assert_allclose(ctrl.last_wrench[:3], [0, 0, 15.0], atol=1e-9)
    with pytest.raises(ValueError, match="O_T_EE"):
        state.O_T_EE = np.zeros(15)
    bad = armscye.CartesianImpedanceConfig()
    bad.stiffness = -np.eye(6)
    with pytest.raises(ValueError):
        armscye.CartesianImpedanceController(bad)


def test_optimal_stretch_stiffness_is_along_the_arm(posture):
    d = np.array([1.0, 0.0, 0.0])
    np.testing.assert_allclose(armscye.stretch_stiffness(d, 200.0), 200.0 * np.outer(d, d))
    config = armscye.OptimalStretchConfig()
    ctrl = armscye.OptimalStretchController(config)
    ctrl.set_posture(posture)
    state = _state_at(posture.p_h)
    ctrl.hold_current_orientation(state)
    ctrl.update(state, 1e-3)
    u = (posture.p_h - posture.p_s) / np.linalg.norm(posture.p_h - posture.p_s)
    np.testing.assert_allclose(ctrl.direction, u, atol=1e-12)
    np.testing.assert_allclose(ctrl.target_position, posture.p_h + config.stretch_distance * u,
                               atol=1e-12)


def test_postures_are_arm_postures_or_3x3_arrays(posture):
    rows = posture.to_array()
    # a (3, 3) array, or a nested list, is rows shoulder, elbow, hand
    for given in (rows, rows.tolist(), rows.astype(np.float32)):
        p = armscye.ArmPosture(given)
        np.testing.assert_allclose(p.to_array(), rows, atol=1e-6)
        np.testing.assert_allclose(p.p_e, rows[1], atol=1e-6)
    a = armscye.make_arm_model(rows)
    b = armscye.make_arm_model(posture)
    assert a.l_upper == b.l_upper and a.l_fore == b.l_fore
    np.testing.assert_array_equal(a.R_ref, b.R_ref)
    np.testing.assert_array_equal(armscye.inverse_kinematics(a, rows),
                                  armscye.inverse_kinematics(b, posture))
    assert armscye.elbow_angle(rows) == armscye.elbow_angle(posture)
    # any other shape is a ValueError naming the expected one and the one given
    for bad, shape in ((np.zeros((2, 3)), r"\(2, 3\)"), (np.zeros(9), r"\(9,\)"),
                       (np.zeros((3, 3, 1)), r"\(3, 3, 1\)"), ([[0.0, 0.0, 0.0]], r"\(1, 3\)")):
        with pytest.raises(ValueError, match=r"expected an ArmPosture or a \(3, 3\) array.*" +
                           shape):
            armscye.ArmPosture(bad)
        with pytest.raises(ValueError, match=r"\(3, 3\) array.*" + shape):
            armscye.make_arm_model(bad)
    with pytest.raises(ValueError, match=r"\(3, 3\)"):
        armscye.make_dressing_frame(np.zeros((3, 2)), np.array([0.0, 0.0, 1.0]))


def test_non_finite_hand_samples_are_value_errors(posture):
    model = armscye.make_arm_model(posture)
    config = armscye.EstimatorConfig()
    hands = np.tile(posture.p_h, (5, 1))
    for bad in (np.nan, np.inf, -np.inf):
        h = hands.copy()
        h[3, 1] = bad
        with pytest.raises(ValueError, match="row 3 is not finite"):
            armscye.estimate(model, config, posture, h)
        state = armscye.init_estimator(model, posture)
        with pytest.raises(ValueError, match="p_h: expected finite"):
            armscye.estimate_step(model, config, state, h[3])
        # the rejected sample left the state as it was
        np.testing.assert_array_equal(state.q, armscye.init_estimator(model, posture).q)
        assert state.steps == 0


def test_controller_periods_are_checked(posture):
    ctrl = armscye.CartesianImpedanceController()
    state = _state_at([0.5, 0.0, 0.4])
    ctrl.hold(state)
    stretch = armscye.OptimalStretchController()
    stretch.set_posture(posture)
    for dt in (0.0, -1e-3, float("nan")):
        with pytest.raises(ValueError, match="dt: expected a positive finite period"):
            ctrl.update(state, dt)
        with pytest.raises(ValueError, match="dt"):
            stretch.update(state, dt)


def test_free_shoulder_estimator_is_bound(posture):
    still = np.tile([0.1, 0.2, 0.3], (5, 1))
    assert np.all(np.isinf(armscye.fit_shoulder_q(still)))  # the paper's fixed shoulder
    moving = np.array([[0.0, 0.0, 0.0], [0.01, 0.0, 0.0], [0.03, 0.0, 0.0]])
    q = armscye.fit_shoulder_q(moving)
    assert q[0] == pytest.approx(1.0 / 5e-4) and q[1] == pytest.approx(10.0 * q[0])
    with pytest.raises(ValueError):
        armscye.fit_shoulder_q(np.zeros((4, 2)))
    with pytest.raises(ValueError):
        armscye.fit_shoulder_q(np.array([[0.0, 0.0, np.nan], [0.0, 0.0, 0.0]]))
    model = armscye.make_arm_model(posture)
    config = armscye.EstimatorConfig()
    config.Q_shoulder = np.array([1e4, 1e4, 1e4])
    state = armscye.init_estimator(model, posture)
    armscye.estimate_step(model, config, state, posture.p_h + np.array([0.001, 0.0, 0.0]))
    assert np.linalg.norm(state.o_shoulder) > 0.0
