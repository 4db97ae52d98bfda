"""alsm.Network: runs on numpy arrays, refuses bad input without changing the state, and
saves and loads its state."""

import copy
import pickle

import numpy as np
import pytest

import alsm


def reach(object_index, steps=300, n_objects=2):
    """STO of a hand closing on one object and moving away from the others."""
    sto = np.full((steps, n_objects), -60.0, dtype=np.float32)
    sto[:, object_index] = 300.0
    return sto


def learned(arithmetic="f32", reaches=4):
    """A network that has stepped and been rewarded: a state with something in it."""
    net = alsm.Network(n_objects=2, seed=3, arithmetic=arithmetic)
    for r in range(reaches):
        target = r % 2
        net.set_target(target)
        net.run(reach(target))
        net.reward("auto", target)
    net.set_target(0)
    net.run(reach(0, steps=50))
    return net


def test_run_takes_a_T_by_n_array_and_returns_the_outputs_after_each_step():
    net = alsm.Network(n_objects=2, seed=1)
    net.set_target(0)
    sto = reach(0, steps=400)
    out = net.run(sto)
    assert out.shape == (400, 2)
    assert out.dtype == np.float32
    assert np.array_equal(out[-1], net.outputs())
    assert net.stats()["steps"] == 400
    assert net.stats()["learning_step"] == 400
    # The reservoir fired, so the outputs moved away from zero.
    assert net.stats()["spikes"] > 0
    assert np.any(out[-1] != 0.0)


def test_run_is_the_same_as_one_step_per_row():
    a = alsm.Network(n_objects=2, seed=5)
    b = alsm.Network(n_objects=2, seed=5)
    sto = reach(1, steps=200)
    a.set_target(1)
    b.set_target(1)
    out = a.run(sto)
    for t, row in enumerate(sto):
        b.step(row)
        assert np.array_equal(out[t], b.outputs())
    assert a.checksum() == b.checksum()
    assert a.save() == b.save()


def test_run_accepts_other_layouts_and_dtypes_as_the_same_values():
    a = alsm.Network(seed=2)
    b = alsm.Network(seed=2)
    sto = reach(0, steps=100)
    a.run(sto)
    # Fortran order and float64 hold the same values: the same steps.
    b.run(np.asfortranarray(sto.astype(np.float64)))
    assert a.save() == b.save()


def test_prediction_reward_and_stats():
    net = learned()
    obj, ambiguity = net.predict()
    assert obj in (0, 1)
    assert 0.0 <= ambiguity <= 100.0
    assert net.predict()[0] == int(np.argmax(net.outputs()))
    before = net.stats()
    assert net.reward("pos_known", 0) == "pos_known"
    assert net.reward("all_neg") == "all_neg"
    after = net.stats()
    assert after["rewards_pos_known"] == before["rewards_pos_known"] + 1
    assert after["rewards_all_neg"] == before["rewards_all_neg"] + 1
    # A reward resets OUT.
    assert np.all(net.outputs() == 0.0)


def test_the_profiles_and_keywords_reach_the_core():
    assert alsm.Network().config()["lr"] == "R6"
    improved = alsm.Network(profile="improved").config()
    assert (improved["lr"], improved["cl"], improved["rule"]) == ("R0", "L6", alsm.RULE_IMPROVED)
    net = alsm.Network(n_objects=3, seed=9, lr="R3", cl=2, eta=0.02, tf=1000)
    c = net.config()
    assert (c["n_objects"], c["seed"], c["lr"], c["cl"], c["tf"]) == (3, 9, "R3", "L2", 1000)
    assert c["eta"] == pytest.approx(0.02)
    # The configuration rebuilds the same network.
    again = alsm.Network(**c)
    assert again.save() == net.save()


@pytest.mark.parametrize(
    "keywords, named",
    [
        ({"n_objects": 0}, "n_objects"),
        ({"n_objects": alsm.MAX_OBJECTS + 1}, "n_objects"),
        ({"eta": -1.0}, "eta"),
        ({"eta": float("nan")}, "eta"),
        ({"charge_unit": 1e9}, "charge_unit"),
        ({"inhibitory_ratio": float("inf")}, "inhibitory_ratio"),
        ({"input_gain": -2e4}, "input_gain"),
        ({"tf": 0}, "tf"),
        ({"tf": -3}, "tf"),
        ({"rule": 1 << 20}, "rule"),
        ({"seed": -1}, "seed"),
        ({"seed": 2**64}, "seed"),
        ({"lr": 7}, "LR setting"),
        ({"cl": "L9"}, "CL setting"),
        ({"profile": "fast"}, "profile"),
        ({"arithmetic": "f64"}, "arithmetic"),
    ],
)
def test_a_configuration_out_of_range_is_refused_by_name(keywords, named):
    with pytest.raises(ValueError, match=named):
        alsm.Network(**keywords)


def test_a_seed_that_is_not_an_int_is_a_type_error():
    with pytest.raises(TypeError):
        alsm.Network(seed="1")


@pytest.mark.parametrize("arithmetic", ["f32", "fixed"])
@pytest.mark.parametrize(
    "bad_call",
    [
        pytest.param(lambda n: n.step(np.zeros(3, np.float32)), id="step-length"),
        pytest.param(lambda n: n.step(np.float32([1.0, np.nan])), id="step-nan"),
        pytest.param(lambda n: n.step(np.float32([np.inf, 0.0])), id="step-inf"),
        pytest.param(lambda n: n.run(np.zeros((10, 3), np.float32)), id="run-width"),
        pytest.param(lambda n: n.run(np.zeros(2, np.float32)), id="run-1d"),
        pytest.param(
            lambda n: n.run(np.vstack([reach(0, 100), np.float32([[0.0, np.nan]])])),
            id="run-nan-in-last-row",
        ),
        pytest.param(
            lambda n: n.run(np.vstack([reach(0, 100), np.float32([[-np.inf, 0.0]])])),
            id="run-inf-in-last-row",
        ),
        pytest.param(lambda n: n.set_target(2), id="target-range"),
        pytest.param(lambda n: n.set_target(-1), id="target-negative"),
        pytest.param(lambda n: n.reward("pos_known", 2), id="reward-object-range"),
        pytest.param(lambda n: n.reward("auto", -1), id="reward-object-negative"),
        pytest.param(lambda n: n.reward("auto"), id="reward-auto-no-object"),
        pytest.param(lambda n: n.reward("pos_known"), id="reward-known-no-object"),
        pytest.param(lambda n: n.reward("good", 0), id="reward-unknown-kind"),
    ],
)
def test_bad_input_is_refused_and_leaves_the_state_as_it_was(arithmetic, bad_call):
    net = learned(arithmetic)
    blob, checksum, target = net.save(), net.checksum(), net.target
    outputs = net.outputs().copy()
    with pytest.raises(ValueError):
        bad_call(net)
    assert net.save() == blob
    assert net.checksum() == checksum
    assert net.target == target
    assert np.array_equal(net.outputs(), outputs)


@pytest.mark.parametrize("arithmetic", ["f32", "fixed"])
def test_save_and_load_continue_bit_for_bit(arithmetic):
    net = learned(arithmetic)
    blob = net.save()
    restored = alsm.Network.load(blob)
    assert restored.arithmetic == arithmetic
    assert restored.save() == blob
    assert restored.config() == net.config()
    # Both go on with the same steps and rewards to the same state.
    sto = reach(1, steps=150)
    for n in (net, restored):
        n.set_target(1)
        n.run(sto)
        n.reward("auto", 1)
    assert restored.save() == net.save()
    assert restored.checksum() == net.checksum()


def test_the_two_arithmetics_save_different_blobs_of_their_own():
    f, q = learned("f32"), learned("fixed")
    assert len(f.save()) != len(q.save())
    assert alsm.Network.load(q.save()).arithmetic == "fixed"


def test_a_damaged_blob_is_refused():
    blob = bytearray(learned().save())
    with pytest.raises(ValueError, match="CRC"):
        alsm.Network.load(bytes(blob[:100] + bytes([blob[100] ^ 1]) + blob[101:]))
    with pytest.raises(ValueError):
        alsm.Network.load(bytes(blob[:50]))
    with pytest.raises(ValueError, match="magic"):
        alsm.Network.load(b"not a network at all, but long enough to be read")


def test_pickle_and_copy_go_through_the_blob():
    net = learned()
    for other in (pickle.loads(pickle.dumps(net)), copy.deepcopy(net), copy.copy(net)):
        assert other is not net
        assert other.save() == net.save()


def test_the_package_docstring_example_runs():
    import doctest

    result = doctest.testmod(alsm)
    assert result.attempted > 0 and result.failed == 0
