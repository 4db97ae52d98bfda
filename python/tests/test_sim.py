"""alsm.sim: the same runs as the alsm-sim command, number for number."""

import csv
import json
import os
import pathlib
import shutil
import signal
import subprocess
import threading

import pytest

import alsm

REPO = pathlib.Path(__file__).resolve().parents[2]


def alsm_sim():
    """The alsm-sim binary: $ALSM_SIM, or this checkout's, built by cargo."""
    path = os.environ.get("ALSM_SIM")
    if path:
        return path
    if shutil.which("cargo") is None:
        pytest.skip("no ALSM_SIM and no cargo to build alsm-sim")
    subprocess.run(["cargo", "build", "--quiet", "-p", "alsm-sim"], cwd=REPO, check=True)
    return str(REPO / "target" / "debug" / "alsm-sim")


def cli_record(*args):
    """The `run` object of `alsm-sim run --json` for these options."""
    out = subprocess.run(
        [alsm_sim(), "run", "--json", *args], capture_output=True, text=True, check=True
    ).stdout
    return json.loads(out)["run"]


@pytest.mark.parametrize(
    "cli_args, keywords",
    [
        (
            ["--setting", "C", "--seed", "3", "--learn-secs", "8", "--test-secs", "4"],
            dict(setting="C", seed=3, learn_secs=8, test_secs=4),
        ),
        (
            ["--setting", "b", "--seed", "7", "--profile", "improved", "--lr", "R2",
             "--cl", "1", "--rep", "2", "--learn-secs", "6", "--test-secs", "3"],
            dict(setting="b", seed=7, profile="improved", lr="R2", cl=1, rep=2,
                 learn_secs=6, test_secs=3),
        ),
        (
            ["--setting", "D", "--seed", "11", "--rule", "17", "--network-seed", "5",
             "--learn-secs", "5", "--test-secs", "2.5"],
            dict(setting="D", seed=11, rule=17, network_seed=5, learn_secs=5, test_secs=2.5),
        ),
    ],
)
def test_sim_run_returns_the_record_of_alsm_sim_run_json(cli_args, keywords):
    record = alsm.sim.run(**keywords)
    assert record == cli_record(*cli_args)
    # Not an empty agreement: the run learned and was tested.
    assert record["learn_reaches"] > 0 and record["test_reaches"] > 0


def test_sim_run_refuses_bad_arguments():
    for bad in (
        dict(setting="E"),
        dict(setting="A", profile="best"),
        dict(setting="A", lr="R7"),
        dict(setting="A", cl=-1),
        dict(setting="A", learn_secs=0),
        dict(setting="A", test_secs=float("nan")),
        dict(setting="A", learn_secs=1e6),
    ):
        with pytest.raises(ValueError):
            alsm.sim.run(**bad)


def test_reproduce_runs_the_grid_of_the_sweep(tmp_path):
    records = alsm.sim.reproduce(
        settings="A", reps=1, seed=4, learn_secs=1.5, test_secs=1.5, threads=2,
        out=tmp_path, progress=False,
    )
    # 7 LR x 7 CL x 1 repetition, in grid order: LR, then CL.
    assert len(records) == 49
    assert [(r["lr"], r["cl"]) for r in records[:2]] == [("R0", "L0"), ("R0", "L1")]
    assert records[-1]["lr"] == "R6" and records[-1]["cl"] == "L6"
    # Each cell is the single run at its coordinates.
    for i in (0, 17, 48):
        r = records[i]
        assert r == alsm.sim.run(
            setting="A", seed=4, lr=r["lr"], cl=r["cl"], rep=0, learn_secs=1.5, test_secs=1.5
        )
    # The report of `alsm-sim reproduce --out` is written, one row per run.
    with open(tmp_path / "runs.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 49
    # Seeds are decimal text in both (JSON numbers would round those above 2^53).
    assert [row["seed"] for row in rows] == [r["seed"] for r in records]
    assert all(int(r["seed"]) >= 0 for r in records)


def test_reproduce_takes_a_list_of_settings_once_each_in_order():
    records = alsm.sim.reproduce(
        settings=["B", "A", "B"], reps=1, learn_secs=1, test_secs=1, progress=False
    )
    assert len(records) == 2 * 49
    assert records[0]["setting"] == "A" and records[-1]["setting"] == "B"
    with pytest.raises(ValueError):
        alsm.sim.reproduce(settings="A,Q", reps=1)
    with pytest.raises(ValueError):
        alsm.sim.reproduce(settings="A", reps=0)
    with pytest.raises(ValueError):
        alsm.sim.reproduce(settings="A", reps=1, threads=0)
    with pytest.raises(ValueError, match="seed"):
        alsm.sim.reproduce(settings="A", reps=1, seed=-1)


def test_ctrl_c_stops_a_sweep_with_keyboard_interrupt(tmp_path):
    # SIGINT half a second in, as Ctrl-C would send it, into a sweep of 4,900 short runs
    # on one thread. Without the stop the sweep would finish, write its report, and only
    # then meet the KeyboardInterrupt.
    timer = threading.Timer(0.5, signal.raise_signal, args=(signal.SIGINT,))
    timer.start()
    try:
        with pytest.raises(KeyboardInterrupt):
            alsm.sim.reproduce(
                settings="A", reps=100, learn_secs=1, test_secs=1, threads=1,
                out=tmp_path / "report", progress=False,
            )
    finally:
        timer.cancel()
    # No report of the stopped sweep: the directory was made for it and is empty.
    assert list((tmp_path / "report").iterdir()) == []


def test_sim_run_refuses_a_negative_seed_as_a_value_error():
    with pytest.raises(ValueError, match="seed"):
        alsm.sim.run("A", seed=-1)
    with pytest.raises(ValueError, match="seed"):
        alsm.sim.run("A", network_seed=-5)


def test_sim_run_reads_an_experiment_file_as_alsm_sim_run_config(tmp_path):
    path = tmp_path / "small.toml"
    path.write_text("[network]\nneurons = 50\neta = 0.02\n")
    record = alsm.sim.run(setting="A", seed=2, learn_secs=5, test_secs=2, config=path)
    assert record == cli_record("--setting", "A", "--seed", "2", "--learn-secs", "5",
                                "--test-secs", "2", "--config", str(path))
    # The file changed the run: not the record of the defaults.
    assert record != alsm.sim.run(setting="A", seed=2, learn_secs=5, test_secs=2)


def test_an_experiment_file_with_an_unknown_key_is_refused_by_name(tmp_path):
    path = tmp_path / "bad.toml"
    path.write_text("[network]\nneurons = 150\nfan_in_typo = 3\n")
    with pytest.raises(ValueError, match="fan_in_typo"):
        alsm.sim.run(setting="A", config=path)
    with pytest.raises(ValueError, match="fan_in_typo"):
        alsm.sim.reproduce(settings="A", reps=1, config=path)
