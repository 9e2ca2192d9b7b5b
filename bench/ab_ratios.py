"""Reads scripts/ab_bench.sh's outputs and prints, per row, each side's fastest pass median and the
median of the per-pass ratios after / before (us; success is the lowest of the passes)."""
import statistics
import sys


def ik_rows(path):
    """bench_ik's table: (robot, start) -> (success %, median us)."""
    rows = {}
    for line in open(path):
        f = line.split()
        if len(f) >= 4 and f[1] in ("mid", "random"):
            try:
                rows[(f[0], f[1])] = (float(f[2]), float(f[3]))
            except ValueError:
                pass
    return rows


def solve_all_rows(path):
    """bench_solve_all's medians: (robot, 'copies' or 'no copies') -> us."""
    rows, table = {}, False
    for line in open(path):
        f = line.split()
        if line.startswith("robot") and "solve_all" in line:
            table = True
            continue
        if table and len(f) >= 9:
            try:
                rows[(f[0], "solve_all")] = float(f[2])
                rows[(f[0], "no copies")] = float(f[5])
            except ValueError:
                table = False
        for name, key in (("iiwa7, joint 3", "iiwa7 joint 3 held"), ("iiwa7, the arm", "iiwa7 arm angle")):
            if line.startswith(name):
                rows[(key, "solve_all")] = float(line.split("solve_all ")[1].split()[0])
                rows[(key, "no copies")] = float(line.split("no copies ")[1].split()[0])
    return rows


def report(title, before, after, value):
    print(f"\n{title}")
    print(f"{'row':34s} {'before':>8s} {'after':>8s} {'ratio':>7s}  per-pass ratios")
    for key in before[0]:
        if not all(key in x for x in before + after):
            continue
        b = [value(x[key]) for x in before]
        a = [value(x[key]) for x in after]
        ratios = [y / x for x, y in zip(b, a) if x > 0]
        name = " ".join(key)
        print(f"{name:34s} {min(b):8.2f} {min(a):8.2f} {statistics.median(ratios):7.3f}  "
              + " ".join(f"{r:.2f}" for r in ratios))


def main():
    out, passes = sys.argv[1], int(sys.argv[2])
    for solver in ("auto", "lm"):
        before = [ik_rows(f"{out}/ik_{solver}_before_{k}.txt") for k in range(1, passes + 1)]
        after = [ik_rows(f"{out}/ik_{solver}_after_{k}.txt") for k in range(1, passes + 1)]
        report(f"bench_ik --solver {solver}: fastest pass median (us) and the median per-pass ratio",
               before, after, lambda v: v[1])
        worst = min(v[0] for x in after for v in x.values())
        print(f"lowest success after: {worst:.3f} %")
    before = [solve_all_rows(f"{out}/solve_all_before_{k}.txt") for k in range(1, passes + 1)]
    after = [solve_all_rows(f"{out}/solve_all_after_{k}.txt") for k in range(1, passes + 1)]
    report("bench_solve_all: fastest pass median (us) and the median per-pass ratio", before, after, lambda v: v)


if __name__ == "__main__":
    main()
