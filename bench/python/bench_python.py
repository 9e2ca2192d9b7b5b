"""The Python package's costs, measured against the C++ library in the same process and run, and
PyKDL side by side. Writes Markdown for BENCHMARKS.md (stdout, and --out). Not a test: it checks
nothing but that the KDL chains agree with dhik's FK.

    PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py [--n 5000] [--out FILE]

1. robot.ik's overhead: per target, the wall time of robot.ik(T, seed=i, solver="lm") (time.perf_counter_ns
   around the call) against the C++ solve of the same request, LmSolver::solve timed with
   steady_clock around the call as bench_ik does (dhik._dhik._bench.solve_times), on the same
   targets (bench_ik's: FK of random configurations drawn with seed 7). The passes alternate
   (C++, Python, C++, ...) so that a change in machine load hits both; medians of the passes'
   medians. Also the median per call of (wall - IkResult.time_us), the time outside the solve.
   Goal: at most +1.5 us.
2. ik_batch's throughput against dhik's batch solver on the same targets and seeds: a
   dhik::BatchSolver (what solve_batch runs) made once, its requests built before its clock
   starts, so that only the solves are timed on reused threads; ik_batch keeps its runner too.
   One warm-up run each, then alternating runs, medians. Goal: within 10 %.
3. robot.fk on (N, n): poses per second on one core (fk does not use threads), against a C++ loop
   of dhik::fk on the same q writing into a buffer made beforehand; robot.fk(q) allocates its
   (N, 4, 4) result (first-touch page faults included), robot.fk(q, out=buffer) writes into one
   made beforehand as the C++ loop does. Per second of the thread's CPU time (one core's speed,
   as Google Benchmark's CPU column) and of wall time. Goal: at least 5 million poses per second
   on one core.
4. PyKDL (python3-pykdl), ChainIkSolverPos_LMA from Python on the same targets, beside
   robot.ik(solver="lm") (the default, auto, would answer the closed-form robots without
   iterating): the chain built from the D-H table as bench/kdl_compare.cpp builds it, unit weights, eps
   1e-6, maxiter 500; restarts from random q within the limits until success or the 5 ms budget,
   success judged on dhik's FK for both (1e-6 m, 1e-6 rad, q within the limits).
5. robot.ik_all_batch (every solution, copies=False) against dhik::BatchSolver::solve_all on the
   same targets with its requests and sets made beforehand (dhik._dhik._bench.AllTimer), and a
   Python loop of robot.ik_all: targets per second, alternating runs after a warm-up, medians.
   ik_all_batch also copies each solution's row out of its set, on the calling thread.
6. The default solver (auto since 2026-12-23, the closed form where the robot's class has one)
   beside solver="lm", from Python on the same targets: robot.ik's median wall per call and
   ik_batch's targets per second on one thread, the two taking turns, medians over the passes.
7. robot.ik_all_batch with copies (the default) on --all-n targets: microseconds a target (the
   median of --runs calls) and the minor page faults of a call (resource.getrusage), beside the
   solves' own median time_us: with a UR arm's copies the rows are 460 a target, so that the cost
   of memory touched for the first time shows.
--sections picks some of them (default: all), e.g. --sections 5.
"""

import argparse
import datetime
import os
import platform
import resource
import statistics
import sys
import time

import numpy as np

import dhik
from dhik._dhik import _bench

ROBOTS = ["puma560", "ur5", "iiwa7", "panda", "stanford"]


def cpu_model():
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown"


def targets_for(robot, n, seed=7):
    """bench_ik's targets for --seed 7: FK of configurations drawn with dhik's RNG in order."""
    return robot.fk(robot.random_configurations(n, seed))


def ik_overhead(robot, targets, passes):
    """Medians over the passes of: the C++ median, robot.ik's wall median, its time_us median, the
    pass's (wall median - C++ median), and the pass's median of (wall - time_us) per call."""
    ts = list(targets)  # the (4, 4) views, made before any clock starts
    pc = time.perf_counter_ns
    cpp, py, inside, overhead, outside = [], [], [], [], []
    wall = np.empty(len(ts))
    solve = np.empty(len(ts))
    for _ in range(passes):
        cpp.append(float(np.median(_bench.solve_times(robot, targets))))
        for i, t in enumerate(ts):
            t0 = pc()
            r = robot.ik(t, seed=i, solver="lm")
            t1 = pc()
            wall[i] = (t1 - t0) * 1e-3
            solve[i] = r.time_us
        py.append(float(np.median(wall)))
        inside.append(float(np.median(solve)))
        overhead.append(py[-1] - cpp[-1])
        outside.append(float(np.median(wall - solve)))
    return [statistics.median(v) for v in (cpp, py, inside, overhead, outside)]


def timer_cost():
    pc = time.perf_counter_ns
    d = np.empty(10000)
    for i in range(len(d)):
        t0 = pc()
        t1 = pc()
        d[i] = (t1 - t0) * 1e-3
    return float(np.median(d))


def batch_throughput(robot, targets, threads, runs):
    """Solves per second (medians over the runs) of the C++ BatchSolver and of ik_batch, and the
    median over the runs of each run's Python / C++ throughput (the two are adjacent in time)."""
    timer = _bench.BatchTimer(robot, targets, threads, 0)
    timer.run()  # warm-up, both sides: threads started, workspaces used once
    robot.ik_batch(targets, threads=threads, seed=0, solver="lm")
    cpp, py = [], []
    for _ in range(runs):
        cpp.append(timer.run())
        t0 = time.perf_counter()
        r = robot.ik_batch(targets, threads=threads, seed=0, solver="lm")
        py.append(time.perf_counter() - t0)
        assert len(r) == len(targets)
    n = len(targets)
    return n / statistics.median(cpp), n / statistics.median(py), statistics.median(c / p for c, p in zip(cpp, py))


def all_batch_throughput(robot, targets, threads, runs, loop_n):
    """Targets per second (medians over the runs) of the C++ BatchSolver::solve_all, of ik_all_batch
    and of a Python loop of ik_all over the first loop_n targets; the rows ik_all_batch returned."""
    timer = _bench.AllTimer(robot, targets, threads, False)
    timer.run()  # warm-up, both sides
    robot.ik_all_batch(targets, threads=threads, copies=False)
    cpp, py, loop = [], [], []
    for _ in range(runs):
        seconds, rows = timer.run()
        cpp.append(seconds)
        t0 = time.perf_counter()
        r = robot.ik_all_batch(targets, threads=threads, copies=False)
        py.append(time.perf_counter() - t0)
        assert len(r.target) == rows, (len(r.target), rows)
        t0 = time.perf_counter()
        for t in targets[:loop_n]:
            robot.ik_all(t, copies=False)
        loop.append((time.perf_counter() - t0) / loop_n * len(targets))
    n = len(targets)
    return n / statistics.median(cpp), n / statistics.median(py), n / statistics.median(loop), rows


def fk_throughput(robot, qs, runs):
    """Poses per second of wall time and per second of the calling thread's CPU time (user and
    system: a fresh result's page faults count; what Google Benchmark calls CPU), medians over
    the runs, for the C++ loop, robot.fk(q) and robot.fk(q, out=), taking turns. On a shared
    machine the CPU figure is the one core's speed; the wall figure also holds the time other
    programs had the core."""
    wall = {"cpp": [], "py": [], "into": []}
    cpu = {"cpp": [], "py": [], "into": []}
    out = np.zeros((len(qs), 4, 4))  # touched before any clock starts, as the C++ side's buffer
    calls = {
        "cpp": lambda: _bench.fk_seconds(robot, qs),  # (wall, CPU) of its loop
        "py": lambda: robot.fk(qs),
        "into": lambda: robot.fk(qs, out=out),
    }
    for _ in range(runs):
        for key, call in calls.items():
            w0, c0 = time.perf_counter(), time.thread_time()
            result = call()
            c1, w1 = time.thread_time(), time.perf_counter()
            if key == "cpp":  # the C++ side times its loop alone, not the making of its buffer
                w0, w1, c0, c1 = 0.0, result[0], 0.0, result[1]
            wall[key].append(w1 - w0)
            cpu[key].append(c1 - c0)
            del result
    n = len(qs)
    return {k: (n / statistics.median(wall[k]), n / statistics.median(cpu[k])) for k in calls}


# ---------------------------------------------------------------------------------------------
# PyKDL


def kdl_chain(kdl, robot):
    """The chain bench/kdl_compare.cpp builds: each D-H row split as pre * joint(q) * post, the
    constants between two joint motions folded into one segment's tip."""
    dh = robot.dh_table()
    n = robot.dof

    def frame(m):
        return kdl.Frame(kdl.Rotation(*m[:3, :3].ravel()), kdl.Vector(*m[:3, 3]))

    pre, post = [], []
    for a, alpha, d, theta in dh:
        if robot.convention == "standard":
            pre.append(kdl.Frame.Identity())
            post.append(kdl.Frame.DH(a, alpha, d, theta))
        else:
            pre.append(kdl.Frame(kdl.Rotation.RotX(alpha), kdl.Vector(a, 0, 0)))
            post.append(kdl.Frame(kdl.Rotation.RotZ(theta), kdl.Vector(0, 0, d)))
    chain = kdl.Chain()
    root = frame(robot.base) * pre[0]
    if not kdl.Equal(root, kdl.Frame.Identity(), 1e-15):
        chain.addSegment(kdl.Segment("base", kdl.Joint(kdl.Joint.Fixed), root))
    for i, (name, kind) in enumerate(zip(robot.joint_names, robot.joint_types)):
        axis = kdl.Joint.RotZ if kind == "revolute" else kdl.Joint.TransZ
        tip = post[i] * (pre[i + 1] if i + 1 < n else frame(robot.tool))
        chain.addSegment(kdl.Segment(name, kdl.Joint(name, axis), tip))
    return chain


def check_chain(kdl, robot, chain):
    fk = kdl.ChainFkSolverPos_recursive(chain)
    q = kdl.JntArray(robot.dof)
    f = kdl.Frame()
    worst = 0.0
    for qs in robot.random_configurations(100, 0xF00D):
        for j, v in enumerate(qs):
            q[j] = v
        fk.JntToCart(q, f)
        m = np.array([[f.M[r, c] for c in range(3)] + [f.p[r]] for r in range(3)])
        worst = max(worst, float(np.abs(m - robot.fk(qs)[:3]).max()))
    if worst > 1e-9:
        raise SystemExit(f"{robot.name}: the KDL chain's FK disagrees with dhik's by {worst:.3g}")
    return worst


def success(robot, target, q):
    t = robot.fk(q)
    p = np.linalg.norm(t[:3, 3] - target[:3, 3])
    c = (np.trace(target[:3, :3].T @ t[:3, :3]) - 1) / 2
    s = np.linalg.norm(target[:3, :3].T @ t[:3, :3] - t[:3, :3].T @ target[:3, :3]) / (2 * np.sqrt(2))
    return p <= 1e-6 and np.arctan2(s, c) <= 1e-6 and robot.within_limits(q, 1e-9)


def kdl_compare(kdl, robot, targets, budget_s, seed):
    chain = kdl_chain(kdl, robot)
    worst = check_chain(kdl, robot, chain)
    lma = kdl.ChainIkSolverPos_LMA(chain, np.ones(6), 1e-6, 500, 1e-15)
    n = robot.dof
    mid = robot.mid_configuration()
    lower = np.where(np.isfinite(robot.lower), robot.lower, -np.pi)
    upper = np.where(np.isfinite(robot.upper), robot.upper, np.pi)
    q_init, q_out = kdl.JntArray(n), kdl.JntArray(n)
    rng = np.random.default_rng(seed)
    times = {"dhik": [], "kdl": []}
    ok = {"dhik": 0, "kdl": 0}
    attempts = []
    pc = time.perf_counter
    for i, target in enumerate(targets):
        t0 = pc()
        r = robot.ik(target, seed=i, solver="lm")
        t1 = pc()
        times["dhik"].append((t1 - t0) * 1e6)
        ok["dhik"] += bool(success(robot, target, r.q))
        t0 = pc()
        goal = kdl.Frame(kdl.Rotation(*target[:3, :3].ravel()), kdl.Vector(*target[:3, 3]))
        start = mid
        tries = 0
        while True:
            for j in range(n):
                q_init[j] = start[j]
            lma.CartToJnt(q_init, goal, q_out)
            tries += 1
            q = np.array([q_out[j] for j in range(n)])
            if success(robot, target, q):
                ok["kdl"] += 1
                break
            if pc() - t0 >= budget_s:
                break
            start = rng.uniform(lower, upper)
        times["kdl"].append((pc() - t0) * 1e6)
        attempts.append(tries)
    return worst, times, ok, float(np.mean(attempts))


def default_beside_lm(robot, targets, passes):
    """Medians over the passes of robot.ik's median wall per call (us) and of ik_batch's targets per
    second on one thread, for the default solver and for solver="lm", taking turns."""
    ts = list(targets)
    pc = time.perf_counter_ns
    wall = np.empty(len(ts))
    single = {"default": [], "lm": []}
    batch = {"default": [], "lm": []}
    for _ in range(passes):
        for name, options in (("default", {}), ("lm", {"solver": "lm"})):
            for i, t in enumerate(ts):
                t0 = pc()
                robot.ik(t, seed=i, **options)
                wall[i] = (pc() - t0) * 1e-3
            single[name].append(float(np.median(wall)))
            t0 = time.perf_counter()
            robot.ik_batch(targets, threads=1, seed=0, **options)
            batch[name].append(len(ts) / (time.perf_counter() - t0))
    return ({k: statistics.median(v) for k, v in single.items()},
            {k: statistics.median(v) for k, v in batch.items()})


def all_batch_with_copies(robot, targets, threads, runs):
    """Medians over the runs of ik_all_batch's wall time a target (us) and of its minor page faults,
    the rows, and the solves' median time_us."""
    walls, faults = [], []
    for _ in range(runs):
        f0 = resource.getrusage(resource.RUSAGE_SELF).ru_minflt
        t0 = time.perf_counter()
        b = robot.ik_all_batch(targets, threads=threads)
        walls.append((time.perf_counter() - t0) / len(targets) * 1e6)
        faults.append(resource.getrusage(resource.RUSAGE_SELF).ru_minflt - f0)
        rows, solve = len(b.target), float(np.median(b.time_us))
        del b
    return statistics.median(walls), statistics.median(faults), rows, solve


# ---------------------------------------------------------------------------------------------


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=5000, help="targets per robot for robot.ik's overhead")
    parser.add_argument("--passes", type=int, default=5, help="alternating passes for the overhead")
    parser.add_argument("--batch-n", type=int, default=20000, help="targets per batch")
    parser.add_argument("--fk-n", type=int, default=1_000_000, help="configurations per FK batch")
    parser.add_argument("--kdl-n", type=int, default=1000, help="targets per robot for the PyKDL comparison")
    parser.add_argument("--runs", type=int, default=9, help="alternating runs for batches")
    parser.add_argument("--fk-runs", type=int, default=9, help="runs of each FK variant")
    parser.add_argument("--robots", default=",".join(ROBOTS))
    parser.add_argument("--out", help="also write the Markdown here")
    parser.add_argument("--loop-n", type=int, default=2000, help="targets of the ik_all loop (section 5)")
    parser.add_argument("--all-n", type=int, default=2000, help="targets of ik_all_batch with copies (section 7)")
    parser.add_argument("--sections", default="1,2,3,4,5,6,7", help="which of the sections above to run")
    args = parser.parse_args(argv)
    sections = {int(x) for x in args.sections.split(",")}
    robots = [dhik.Robot.load(name) for name in args.robots.split(",")]
    lines = []

    def emit(text=""):
        lines.append(text)
        print(text, flush=True)

    emit("## Python (dhik package)")
    emit()
    given = sys.argv[1:] if argv is None else list(argv)
    emit("- command: `PYTHONPATH=build/python /usr/bin/python3 bench/python/bench_python.py" +
         "".join(" " + a for a in given) + "`")
    emit(f"- machine: {cpu_model()}, {os.cpu_count()} hardware threads; Python {platform.python_version()}, "
         f"numpy {np.__version__}")
    emit(f"- date: {datetime.datetime.now(datetime.timezone.utc).strftime('%Y-%m-%d %H:%M UTC')}")
    emit(f"- time.perf_counter_ns() itself: {timer_cost():.3f} us a pair (inside the Python figures)")
    emit("- load average at the start (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    emit()

    if 1 in sections:
        emit(f"### robot.ik against the C++ solve (N = {args.n} targets per robot, {args.passes} alternating passes; "
             "medians of the passes' medians, us)")
        emit()
        emit("| robot | C++ solve (bench_ik's timing) | robot.ik wall | IkResult.time_us | overhead: wall - C++ | "
             "per call: wall - time_us |")
        emit("|---|--:|--:|--:|--:|--:|")
        for robot in robots:
            cpp, py, inside, overhead, outside = ik_overhead(robot, targets_for(robot, args.n), args.passes)
            emit(f"| {robot.name} | {cpp:.2f} | {py:.2f} | {inside:.2f} | {overhead:+.2f} | {outside:.2f} |")
        emit()

    threads = sorted({1, os.cpu_count() or 1})
    if 2 in sections:
        emit(f"### robot.ik_batch against dhik::BatchSolver (N = {args.batch_n}, same targets and seeds, "
             f"{args.runs} alternating runs after a warm-up; medians, and the median of each run's ratio)")
        emit()
        emit("| robot | threads | C++ solves/s | Python solves/s | Python / C++, paired runs |")
        emit("|---|--:|--:|--:|--:|")
        for robot in robots:
            targets = targets_for(robot, args.batch_n)
            for t in threads:
                cpp, py, ratio = batch_throughput(robot, targets, t, args.runs)
                emit(f"| {robot.name} | {t} | {cpp:,.0f} | {py:,.0f} | {ratio:.3f} |")
        emit()

    if 3 in sections:
        emit(f"### robot.fk on (N, n), N = {args.fk_n:,} (one thread, {args.fk_runs} runs taking turns, medians; "
             "millions of poses per second of CPU time / of wall time)")
        emit()
        emit("| robot | C++ dhik::fk loop | robot.fk(q) | robot.fk(q, out=buffer) | Python / C++ (CPU) | "
             "with out= / C++ (CPU) |")
        emit("|---|--:|--:|--:|--:|--:|")
        for robot in robots:
            qs = robot.random_configurations(args.fk_n, 3)
            r = fk_throughput(robot, qs, args.fk_runs)
            cells = " | ".join(f"{r[k][1] / 1e6:.2f} / {r[k][0] / 1e6:.2f}" for k in ("cpp", "py", "into"))
            emit(f"| {robot.name} | {cells} | {r['py'][1] / r['cpp'][1]:.3f} | {r['into'][1] / r['cpp'][1]:.3f} |")
        emit()

    if 4 in sections:
        try:
            import PyKDL as kdl
        except ImportError:
            emit("PyKDL is not installed (python3-pykdl): no comparison.")
        else:
            emit(f"### PyKDL ChainIkSolverPos_LMA beside robot.ik, from Python (N = {args.kdl_n} targets per robot, "
                 "start at the middle of the limits, 5 ms budget, us)")
            emit()
            emit("| robot | solver | success % | median | mean | p99 | KDL attempts | median ratio KDL / dhik |")
            emit("|---|---|--:|--:|--:|--:|--:|--:|")
            chains = []
            for robot in robots:
                worst, times, ok, attempts = kdl_compare(kdl, robot, targets_for(robot, args.kdl_n), 5e-3, 1)
                chains.append(f"{robot.name} {worst:.1e}")
                med = {k: float(np.median(v)) for k, v in times.items()}
                for key, label in (("dhik", "dhik robot.ik"), ("kdl", "PyKDL LMA")):
                    v = np.array(times[key])
                    ratio = "" if key == "dhik" else f"{med[key] / med['dhik']:.1f}"
                    tries = "" if key == "dhik" else f"{attempts:.2f}"
                    emit(f"| {robot.name} | {label} | {100 * ok[key] / len(v):.1f} | {med[key]:.1f} | {v.mean():.1f} | "
                         f"{np.percentile(v, 99):.1f} | {tries} | {ratio} |")
            emit()
            emit(f"KDL chains: FK agrees with dhik's on 100 random q, worst entry: {', '.join(chains)}. "
                 "Success for both: dhik's FK of the returned q within 1e-6 m and 1e-6 rad, q within the limits "
                 "(1e-9); the KDL loop converts and judges in Python, as a Python user has to.")
        emit()
        emit("- load average at the end (1, 5, 15 min): " + ", ".join(f"{x:.2f}" for x in os.getloadavg()))
    if 5 in sections:
        emit(f"### robot.ik_all_batch against dhik::BatchSolver::solve_all (N = {args.batch_n}, copies=False, "
             f"{args.runs} alternating runs after a warm-up; medians; the loop of robot.ik_all on the first "
             f"{args.loop_n} targets)")
        emit()
        emit("| robot | threads | solutions | C++ targets/s | ik_all_batch targets/s | ik_all_batch / C++ | "
             "loop of ik_all targets/s |")
        emit("|---|--:|--:|--:|--:|--:|--:|")
        for robot in robots:
            if robot.kinematic_class == "general":
                continue  # the numerical method: seeded restarts, not the closed form's sets
            targets = targets_for(robot, args.batch_n)
            for t in threads:
                cpp, py, loop, rows = all_batch_throughput(robot, targets, t, args.runs, args.loop_n)
                emit(f"| {robot.name} | {t} | {rows:,} | {cpp:,.0f} | {py:,.0f} | {py / cpp:.3f} | {loop:,.0f} |")
        emit()

    if 6 in sections:
        emit(f"### The default solver beside solver='lm', from Python (N = {args.n} targets per robot, "
             f"{args.passes} passes taking turns; medians)")
        emit()
        emit("| robot | class | robot.ik default, us | robot.ik lm, us | ik_batch default, targets/s (1 thread) | "
             "ik_batch lm, targets/s | default / lm (batch) |")
        emit("|---|---|--:|--:|--:|--:|--:|")
        for robot in robots:
            single, batch = default_beside_lm(robot, targets_for(robot, args.n), args.passes)
            emit(f"| {robot.name} | {robot.kinematic_class} | {single['default']:.2f} | {single['lm']:.2f} | "
                 f"{batch['default']:,.0f} | {batch['lm']:,.0f} | {batch['default'] / batch['lm']:.2f} |")
        emit()

    if 7 in sections:
        emit(f"### robot.ik_all_batch with copies (N = {args.all_n} targets, {args.runs} calls; medians)")
        emit()
        emit("| robot | threads | rows | us a target | minor page faults a call | solves' median time_us |")
        emit("|---|--:|--:|--:|--:|--:|")
        for robot in robots:
            if robot.kinematic_class == "general":
                continue
            targets = targets_for(robot, args.all_n, 1)
            for t in threads:
                wall, faults, rows, solve = all_batch_with_copies(robot, targets, t, args.runs)
                emit(f"| {robot.name} | {t} | {rows:,} | {wall:.1f} | {faults:,.0f} | {solve:.1f} |")
        emit()

    if args.out:
        with open(args.out, "w") as f:
            f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
