"""The Robot's numpy interface: buffered single calls and batches give casadi's values."""

from __future__ import annotations

import pickle

import casadi as ca
import numpy as np
import pytest

from planner.io import load_robot
from planner.robot import BATCH_CHUNK


@pytest.fixture(scope="module")
def robot():
    return load_robot("models/chula2.yaml")


def test_single_calls_equal_casadi_evaluation(robot):
    """The FunctionBuffer path (sparse outputs densified, column-major read back) gives
    exactly what casadi's own DM evaluation gives."""
    rng = np.random.default_rng(11)
    f = robot.functions
    for _ in range(20):
        q, qd, qdd = rng.normal(size=(3, robot.n))
        assert np.array_equal(robot.fk(q), np.array(f.fk(q)))
        assert np.array_equal(robot.jacobian(q), np.array(f.jacobian(q)))
        assert np.array_equal(robot.mass_matrix(q), np.array(f.mass_matrix(q)))
        assert np.array_equal(robot.frames(q), np.array(f.frames(q)).reshape(robot.n, 4, 4))
        assert np.array_equal(robot.rnea(q, qd, qdd), np.array(f.rnea(q, qd, qdd)).ravel())
        assert np.array_equal(robot.bias(q, qd), np.array(f.bias(q, qd)).ravel())
        k, p = f.energy(q, qd)
        assert robot.energy(q, qd) == (float(k), float(p))


def test_results_are_independent_copies(robot):
    q = np.zeros(robot.n)
    a = robot.fk(q)
    b = robot.fk(np.full(robot.n, 0.3))
    assert not np.array_equal(a, b)
    assert np.array_equal(a, robot.fk(q))


def test_batch_over_several_chunks_equals_single_calls(robot):
    rng = np.random.default_rng(12)
    count = BATCH_CHUNK + 5
    q, qd, qdd = rng.normal(size=(3, count, robot.n))
    tau = robot.rnea_batch(q, qd, qdd)
    for k in (0, 1, BATCH_CHUNK - 1, BATCH_CHUNK, count - 1):
        assert np.array_equal(tau[k], robot.rnea(q[k], qd[k], qdd[k]))


def test_batch_of_a_function_with_structural_zeros(robot):
    """A buffer writes only an output's non-zeros: outputs must be densified first."""
    x = ca.SX.sym("x", 2)
    f = ca.Function("sparse_out", [x], [ca.vertcat(x[0], ca.SX(1, 1), 2 * x[1])])
    assert not f.sparsity_out(0).is_dense()
    inputs = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]])
    (out,) = robot.evaluate_batch(f, inputs)
    assert np.array_equal(out, [[1.0, 0.0, 4.0], [3.0, 0.0, 8.0], [5.0, 0.0, 12.0]])


def test_wrong_shapes_are_rejected(robot):
    with pytest.raises(ValueError, match="5 entries"):
        robot.rnea([0.0] * 4, [0.0] * 5, [0.0] * 5)
    with pytest.raises(ValueError, match="shape"):
        robot.rnea_batch(np.zeros((3, 5)), np.zeros((2, 5)), np.zeros((3, 5)))


def test_robot_pickles_and_still_evaluates(robot):
    q = np.full(robot.n, 0.2)
    expected = robot.rnea(q, q, q)
    clone = pickle.loads(pickle.dumps(robot))
    assert np.array_equal(clone.rnea(q, q, q), expected)
    assert np.array_equal(clone.rnea_batch(q[None], q[None], q[None])[0], expected)


def test_fk_batch_equals_single_calls(robot):
    rng = np.random.default_rng(13)
    q = rng.normal(size=(7, robot.n))
    poses = robot.fk_batch(q)
    assert poses.shape == (7, 4, 4)
    for k in range(7):
        assert np.array_equal(poses[k], robot.fk(q[k]))
    with pytest.raises(ValueError, match="shape"):
        robot.fk_batch(np.zeros((3, 4)))
