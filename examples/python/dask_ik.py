"""A reachability map on a dask.distributed cluster: inverse kinematics for every point of a grid
around the robot, in several tool orientations, cut into numpy chunks that the workers solve with
Robot.ik_batch. The result is the fraction of orientations reached at each grid point.

Each chunk is solved with its first_index (its first target's index in the whole job), so the
result is bit-identical to one ik_batch over all the targets, however the job is cut and wherever
each chunk runs; with --check the script verifies exactly that. The solves use an iteration budget
(budget_ms=0), not a time budget, so a loaded worker gives the same answers as an idle one.

Run it on this machine (a LocalCluster):

    PYTHONPATH=build/python /usr/bin/python3 examples/python/dask_ik.py [--robot ur5] [--grid 12]

On a real cluster (Debian: python3-dask, python3-distributed on every machine):

    # one machine: the scheduler (listens on port 8786)
    dask scheduler
    # every worker machine: one single-threaded worker process per core
    dask worker tcp://SCHEDULER_HOST:8786 --nworkers auto --nthreads 1
    # anywhere: this script, given the scheduler's address
    /usr/bin/python3 examples/python/dask_ik.py --scheduler tcp://SCHEDULER_HOST:8786 --grid 60

Every worker must import the same dhik: install it (cmake --install build) or start the workers
with PYTHONPATH=/path/to/build/python. The robot travels to the workers pickled (a dhik.Robot
pickles into the same robot, bit for bit), each chunk as a numpy array, each result as a
dhik.BatchResult. --threads sets ik_batch's threads per chunk (1 suits one-thread workers).
"""

import argparse
import sys
import time

import numpy as np

import dhik

# Tool orientations tried at every grid point, as unit quaternions (w, x, y, z): pointing down,
# pointing along +x, along +y, and up.
ORIENTATIONS = np.array(
    [
        [0.0, 1.0, 0.0, 0.0],
        [np.sqrt(0.5), 0.0, np.sqrt(0.5), 0.0],
        [np.sqrt(0.5), -np.sqrt(0.5), 0.0, 0.0],
        [1.0, 0.0, 0.0, 0.0],
    ]
)


def make_targets(robot, grid, orientations=ORIENTATIONS):
    """(grid**3 * len(orientations), 7) rows x y z qw qx qy qz: a cube of side 2 * reach_bound
    around the base, each point in every orientation (the orientation varies fastest)."""
    r = robot.reach_bound
    axis = np.linspace(-r, r, grid)
    points = np.stack(np.meshgrid(axis, axis, axis, indexing="ij"), axis=-1).reshape(-1, 3)
    points = points + robot.base[:3, 3]
    rows = np.empty((len(points), len(orientations), 7))
    rows[:, :, :3] = points[:, None, :]
    rows[:, :, 3:] = orientations[None, :, :]
    return rows.reshape(-1, 7)


def solve_chunk(robot, rows, first_index, seed, threads, ik_options):
    """One task: a chunk of targets through ik_batch, seeded by its global index."""
    return robot.ik_batch(rows, seed=seed, first_index=first_index, threads=threads, **ik_options)


def solve_on_cluster(client, robot, rows, chunk=2000, seed=0, threads=1, **ik_options):
    """Solves `rows` on the cluster behind `client`, `chunk` targets per task. Returns a dict of
    arrays over all the targets, in order: q, status, ok, iterations, position_error,
    orientation_error."""
    robot_on_workers = client.scatter(robot, broadcast=True)
    starts = range(0, len(rows), chunk)
    futures = [
        client.submit(solve_chunk, robot_on_workers, rows[a : a + chunk], a, seed, threads, ik_options, pure=False)
        for a in starts
    ]
    parts = client.gather(futures)
    fields = ("q", "status", "ok", "iterations", "position_error", "orientation_error")
    if not parts:
        return {f: getattr(robot.ik_batch(np.zeros((0, 7))), f) for f in fields}
    return {f: np.concatenate([getattr(p, f) for p in parts]) for f in fields}


def reachability(ok, grid, orientations=len(ORIENTATIONS)):
    """The fraction of orientations reached at each grid point, (grid, grid, grid)."""
    return ok.reshape(grid, grid, grid, orientations).mean(axis=-1)


# An iteration budget: the same result on every worker, however loaded.
IK_OPTIONS = dict(budget_ms=0, max_iterations=300)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--robot", default="ur5", help="a built-in robot or a robot file")
    parser.add_argument("--grid", type=int, default=10, help="grid points per axis")
    parser.add_argument("--chunk", type=int, default=1000, help="targets per task")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=1, help="ik_batch threads per task")
    parser.add_argument("--scheduler", help="a dask scheduler's address, e.g. tcp://host:8786 (default: a LocalCluster)")
    parser.add_argument("--workers", type=int, default=2, help="LocalCluster: worker processes")
    parser.add_argument("--check", action=argparse.BooleanOptionalAction, default=None,
                        help="compare with one ik_batch over all the targets (default: on with a LocalCluster)")
    parser.add_argument("--out", help="save the map and the solutions to this .npz file")
    args = parser.parse_args(argv)

    from dask.distributed import Client, LocalCluster

    robot = dhik.Robot.load(args.robot)
    rows = make_targets(robot, args.grid)
    if args.scheduler:
        cluster = None
        client = Client(args.scheduler)
    else:
        cluster = LocalCluster(n_workers=args.workers, threads_per_worker=1, processes=True, dashboard_address=None)
        client = Client(cluster)
    try:
        t0 = time.perf_counter()
        result = solve_on_cluster(client, robot, rows, args.chunk, args.seed, args.threads, **IK_OPTIONS)
        seconds = time.perf_counter() - t0
    finally:
        client.close()
        if cluster is not None:
            cluster.close()

    reach = reachability(result["ok"], args.grid)
    print(f"{robot.name}: {len(rows)} targets ({args.grid}^3 points x {len(ORIENTATIONS)} orientations) in "
          f"{-(-len(rows) // args.chunk)} chunks, {seconds:.2f} s")
    print(f"points reached in every orientation: {(reach == 1).sum()}, in some: {(reach > 0).sum()}, "
          f"in none: {(reach == 0).sum()}")
    if args.out:
        np.savez_compressed(args.out, reachability=reach, targets=rows, **result)

    if args.check if args.check is not None else not args.scheduler:
        whole = robot.ik_batch(rows, seed=args.seed, **IK_OPTIONS)
        same = all(np.array_equal(result[f], getattr(whole, f)) for f in result)
        print("identical to one ik_batch over the same targets:", "yes" if same else "NO")
        return 0 if same else 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
