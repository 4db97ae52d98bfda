"""Runs a reach stream of one's own through an aLSM network.

A hand reaches, again and again, toward one of three objects; the network sees only STO,
each object's closing speed, and learns from a reward at the end of each reach. Then it is
tested on fresh reaches, with no target and no reward, and predicts which object each is
for. The stream is made here with numpy: replace `reach` with your own recordings (one
float32 row per 1 ms step, one column per object).

    python examples/python/reach_stream.py [--arithmetic fixed] [--profile improved]
"""

import argparse

import numpy as np

import alsm

N_OBJECTS = 3
STEPS_PER_REACH = 800  # 0.8 s at 1 ms per step
PAUSE_STEPS = 300  # the hand at rest between reaches


def reach(target, rng):
    """STO of one reach: a bell-shaped closing speed toward `target`, the others receding.

    The speed profile is the minimum-jerk one of a point-to-point movement; noise keeps
    the reaches apart. Units are pixels per second, as the simulator feeds them.
    """
    s = np.linspace(0.0, 1.0, STEPS_PER_REACH, dtype=np.float32)
    bell = 30.0 * s**2 * (1.0 - s) ** 2 / 0.0625  # peaks at 1 at mid-reach
    peak = rng.uniform(250.0, 350.0, size=N_OBJECTS).astype(np.float32)
    sto = -0.3 * peak * bell[:, None]
    sto[:, target] = peak[target] * bell
    sto += rng.normal(0.0, 5.0, size=sto.shape).astype(np.float32)
    rest = np.zeros((PAUSE_STEPS, N_OBJECTS), dtype=np.float32)
    return np.vstack([rest, sto])


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arithmetic", choices=["f32", "fixed"], default="f32")
    parser.add_argument("--profile", choices=["paper", "improved"], default="improved")
    parser.add_argument("--learn-reaches", type=int, default=120)
    parser.add_argument("--test-reaches", type=int, default=30)
    parser.add_argument("--seed", type=int, default=1)
    args = parser.parse_args()

    rng = np.random.default_rng(args.seed)
    steps = args.learn_reaches * (STEPS_PER_REACH + PAUSE_STEPS)
    # tf, the final learning step of the adaptive schedules, is the length of learning.
    net = alsm.Network(
        n_objects=N_OBJECTS, seed=args.seed, profile=args.profile,
        arithmetic=args.arithmetic, tf=steps,
    )

    for _ in range(args.learn_reaches):
        target = int(rng.integers(N_OBJECTS))
        net.set_target(target)
        net.run(reach(target, rng))  # one call into the core for the whole reach
        net.reward("auto", target)

    net.set_target(None)  # testing: no target, no reward
    right = 0
    for _ in range(args.test_reaches):
        target = int(rng.integers(N_OBJECTS))
        net.clear_outputs()
        net.run(reach(target, rng))  # returns OUT after every step, shape (T, 3)
        predicted, _ambiguity = net.predict()
        right += predicted == target
    print(net)
    print(f"learned on {args.learn_reaches} reaches, tested on {args.test_reaches}:")
    print(f"  {right} right ({100.0 * right / args.test_reaches:.0f} %, chance {100 / N_OBJECTS:.0f} %)")
    print(f"  stats: {net.stats()}")
    print(f"  the learned state is {len(net.save())} bytes (alsm.Network.load reads it back)")


if __name__ == "__main__":
    main()
