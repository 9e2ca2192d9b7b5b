"""examples/python/dask_ik.py on a LocalCluster: the map cut into chunks on the workers is the same,
bit for bit, as one ik_batch over the same targets."""

import importlib.util
import os

import numpy as np
import pytest

import dhik

distributed = pytest.importorskip("distributed")

EXAMPLE = os.path.join(os.path.dirname(__file__), "..", "..", "examples", "python", "dask_ik.py")


def load_example():
    spec = importlib.util.spec_from_file_location("dask_ik", EXAMPLE)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


# Debian 12's distributed + tornado warn about their own event loop, not about this test.
@pytest.mark.filterwarnings("ignore:make_current is deprecated:DeprecationWarning")
def test_the_cluster_gives_the_same_bits_as_one_batch():
    example = load_example()
    robot = dhik.Robot.load("iiwa7")
    grid = 6
    rows = example.make_targets(robot, grid)
    assert rows.shape == (grid**3 * len(example.ORIENTATIONS), 7)
    cluster = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=False, dashboard_address=None)
    try:
        with distributed.Client(cluster) as client:
            # 97 targets a chunk: chunks that do not line up with anything
            result = example.solve_on_cluster(client, robot, rows, chunk=97, seed=3, **example.IK_OPTIONS)
    finally:
        cluster.close()
    whole = robot.ik_batch(rows, seed=3, **example.IK_OPTIONS)
    for field, values in result.items():
        np.testing.assert_array_equal(values, getattr(whole, field), err_msg=field)
    # A sanity check of the map itself: nothing beyond the reach bound is reached, something is.
    reach = example.reachability(result["ok"], grid)
    distance = np.linalg.norm(rows[:, :3] - robot.base[:3, 3], axis=1)
    assert not result["ok"][distance > robot.reach_bound].any()
    assert 0 < (reach > 0).sum() < grid**3
    converged = result["ok"]
    np.testing.assert_array_less(result["position_error"][converged], 1e-6 + 1e-12)
