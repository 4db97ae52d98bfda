"""The scripts in examples/python run, and Fig. 10's redraw agrees with env.csv."""

import csv
import pathlib
import re
import subprocess
import sys

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
EXAMPLES = REPO / "examples" / "python"


def test_the_reach_stream_example_learns_and_tests():
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "reach_stream.py"), "--learn-reaches", "12",
         "--test-reaches", "6"],
        capture_output=True, text=True, check=True,
    ).stdout
    right = int(re.search(r"(\d+) right", out).group(1))
    assert 0 <= right <= 6
    assert "learning_step': 13200" in out  # 12 reaches of 1100 steps, all with a target


def test_the_fig10_redraw_gives_the_groups_of_env_csv(tmp_path):
    pytest.importorskip("matplotlib")
    out = subprocess.run(
        [sys.executable, str(EXAMPLES / "fig10.py"), str(REPO / "results" / "runs.csv"),
         "--out", str(tmp_path / "fig10.png")],
        capture_output=True, text=True, check=True,
    ).stdout
    drawn = {}
    pattern = r"^(\w)\s+(.+?)\s+n=\s*(\d+)\s+([\d.]+) % \(([\d.]+)-([\d.]+)\)$"
    for m in re.finditer(pattern, out, re.M):
        drawn[m.group(1), m.group(2)] = (int(m.group(3)), float(m.group(4)),
                                         float(m.group(5)), float(m.group(6)))
    with open(REPO / "results" / "env.csv", newline="") as f:
        for row in csv.DictReader(f):
            env = drawn[row["setting"], f"Env ({row['reading']})"]
            assert env[0] == int(row["env_runs"])
            assert env[1] == pytest.approx(float(row["env_mean_pct"]), abs=0.01)
            assert env[2] == pytest.approx(float(row["env_ci95_low"]), abs=0.01)
            assert env[3] == pytest.approx(float(row["env_ci95_high"]), abs=0.01)
            assert env[2] <= env[1] <= env[3]
            not_env = drawn[row["setting"], "!Env"]
            assert not_env[1] == pytest.approx(float(row["not_env_mean_pct"]), abs=0.01)
    assert (tmp_path / "fig10.png").stat().st_size > 0
