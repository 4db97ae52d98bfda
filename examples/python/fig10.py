"""Redraws Fig. 10 (success with and without the ambiguity-driven settings) from runs.csv.

Reads the sweep's runs.csv, one row per run as `alsm-sim reproduce` (or
`alsm.sim.reproduce(out=...)`) writes it, groups each setting's runs as the simulator
does, and draws the bars with matplotlib:
- Env (either): LR or CL adaptive (R5/R6 or L5/L6, Table I);
- Env (both): LR and CL both adaptive;
- !Env: neither (R0-R4 with L0-L4).
Bars are the mean success in percent; error bars the 95 % confidence interval of the mean
(Student's t), as in the simulator's env.csv.

    python examples/python/fig10.py [results/runs.csv] [--out fig10_python.png]
"""

import argparse
import csv
import math
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt  # noqa: E402

ADAPTIVE_LR = {"R5", "R6"}
ADAPTIVE_CL = {"L5", "L6"}
GROUPS = ["Env (either)", "Env (both)", "!Env"]
CHANCE = {"A": 50.0, "B": 50.0, "C": 25.0, "D": 25.0}  # 1 / objects in the scene

# t(0.975, df) for df = 1..30; past 30 the normal 1.96.
T975 = [12.706, 4.303, 3.182, 2.776, 2.571, 2.447, 2.365, 2.306, 2.262, 2.228,
        2.201, 2.179, 2.160, 2.145, 2.131, 2.120, 2.110, 2.101, 2.093, 2.086,
        2.080, 2.074, 2.069, 2.064, 2.060, 2.056, 2.052, 2.048, 2.045, 2.042]


def groups_of(lr, cl):
    """The Fig. 10 groups a run of cell (lr, cl) belongs to."""
    a, b = lr in ADAPTIVE_LR, cl in ADAPTIVE_CL
    if not a and not b:
        return ["!Env"]
    return ["Env (either)"] + (["Env (both)"] if a and b else [])


def mean_ci(xs):
    n = len(xs)
    mean = sum(xs) / n
    if n < 2:
        return mean, float("nan")
    sd = math.sqrt(sum((x - mean) ** 2 for x in xs) / (n - 1))
    t = T975[n - 2] if n - 2 < len(T975) else 1.96
    return mean, t * sd / math.sqrt(n)


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("runs", nargs="?", default="results/runs.csv")
    parser.add_argument("--out", default="fig10_python.png")
    args = parser.parse_args()

    success = defaultdict(list)  # (setting, group) -> success % of each run
    with open(args.runs, newline="") as f:
        for row in csv.DictReader(f):
            for g in groups_of(row["lr"], row["cl"]):
                success[row["setting"], g].append(100.0 * float(row["success"]))
    settings = sorted({s for s, _ in success})

    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    width = 0.26
    colours = ["#2a7fd4", "#2aa198", "#9e9e9e"]
    for k, (group, colour) in enumerate(zip(GROUPS, colours)):
        xs, means, cis = [], [], []
        for i, s in enumerate(settings):
            mean, ci = mean_ci(success[s, group])
            xs.append(i + (k - 1) * width)
            means.append(mean)
            cis.append(ci)
            print(f"{s}  {group:13s} n={len(success[s, group]):4d}  {mean:6.2f} % +- {ci:.2f}")
        ax.bar(xs, means, width, yerr=cis, capsize=3, color=colour, label=group)
    for i, s in enumerate(settings):
        ax.hlines(CHANCE[s], i - 1.6 * width, i + 1.6 * width, colors="black",
                  linestyles="dashed", linewidth=1, label="chance" if i == 0 else None)
    ax.set_xticks(range(len(settings)), [f"setting {s}" for s in settings])
    ax.set_ylim(0, 100)
    ax.set_ylabel("success (%)")
    ax.set_title("Env (adaptive LR or CL) vs !Env")
    ax.legend(loc="upper right", ncols=4, fontsize="small", frameon=False)
    ax.set_xlabel("error bars: 95 % confidence interval of the mean over runs; "
                  "dashed: chance (1 / objects)", fontsize="small")
    fig.savefig(args.out, dpi=150)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
