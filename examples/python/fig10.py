"""Redraws Fig. 10 (success with and without the ambiguity-driven settings) from runs.csv.

Reads the sweep's runs.csv, one row per run as `alsm-sim reproduce` (or
`alsm.sim.reproduce(out=...)`) writes it, groups each setting's runs as the simulator
does, and draws the bars with matplotlib:
- Env (either): LR or CL adaptive (R5/R6 or L5/L6, Table I);
- Env (both): LR and CL both adaptive;
- !Env: neither (R0-R4 with L0-L4).
Bars are the mean success in percent; error bars the 95 % intervals the simulator wrote
into env.csv beside runs.csv (a seeded bootstrap over runs, widened to the Wilson interval
of the pooled test reaches; sim/README.md, "Intervals and tests").

    python examples/python/fig10.py [results/runs.csv] [--out fig10_python.png]
"""

import argparse
import csv
import pathlib
from collections import defaultdict

import matplotlib

matplotlib.use("Agg")  # files only, no window
import matplotlib.pyplot as plt  # noqa: E402

ADAPTIVE_LR = {"R5", "R6"}
ADAPTIVE_CL = {"L5", "L6"}
GROUPS = ["Env (either)", "Env (both)", "!Env"]
CHANCE = {"A": 50.0, "B": 50.0, "C": 25.0, "D": 25.0}  # 1 / objects in the scene



def groups_of(lr, cl):
    """The Fig. 10 groups a run of cell (lr, cl) belongs to."""
    a, b = lr in ADAPTIVE_LR, cl in ADAPTIVE_CL
    if not a and not b:
        return ["!Env"]
    return ["Env (either)"] + (["Env (both)"] if a and b else [])


def intervals(env_csv):
    """(setting, group) -> (low, high) of its mean, as env.csv gives them."""
    out = {}
    with open(env_csv, newline="") as f:
        for row in csv.DictReader(f):
            s = row["setting"]
            out[s, f"Env ({row['reading']})"] = (float(row["env_ci95_low"]),
                                                 float(row["env_ci95_high"]))
            out[s, "!Env"] = (float(row["not_env_ci95_low"]), float(row["not_env_ci95_high"]))
    return out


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
    ci = intervals(pathlib.Path(args.runs).with_name("env.csv"))

    fig, ax = plt.subplots(figsize=(8, 4.2), layout="constrained")
    width = 0.26
    colours = ["#2a7fd4", "#2aa198", "#9e9e9e"]
    for k, (group, colour) in enumerate(zip(GROUPS, colours)):
        xs, means, below, above = [], [], [], []
        for i, s in enumerate(settings):
            runs = success[s, group]
            mean = sum(runs) / len(runs)
            low, high = ci[s, group]
            xs.append(i + (k - 1) * width)
            means.append(mean)
            below.append(mean - low)
            above.append(high - mean)
            print(f"{s}  {group:13s} n={len(runs):4d}  {mean:6.2f} % ({low:.2f}-{high:.2f})")
        ax.bar(xs, means, width, yerr=[below, above], capsize=3, color=colour, label=group)
    for i, s in enumerate(settings):
        ax.hlines(CHANCE[s], i - 1.6 * width, i + 1.6 * width, colors="black",
                  linestyles="dashed", linewidth=1, label="chance" if i == 0 else None)
    ax.set_xticks(range(len(settings)), [f"setting {s}" for s in settings])
    ax.set_ylim(0, 100)
    ax.set_ylabel("success (%)")
    ax.set_title("Env (adaptive LR or CL) vs !Env")
    ax.legend(loc="upper right", ncols=4, fontsize="small", frameon=False)
    ax.set_xlabel("error bars: 95 % interval of the mean (env.csv: bootstrap over runs, "
                  "Wilson floor); dashed: chance (1 / objects)", fontsize="small")
    fig.savefig(args.out, dpi=150)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
