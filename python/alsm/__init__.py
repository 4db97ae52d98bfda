"""The adaptive Liquid State Machine of Baraglia, Nagai and Asada, from Python.

``alsm.Network`` is the core's network (the same Rust code as the C library and the
firmware builds), with numpy arrays in and out; ``alsm.sim`` runs the simulator's arm
world and the paper's experiments, with the same numbers as the ``alsm-sim`` command.

>>> import numpy as np, alsm
>>> net = alsm.Network(n_objects=2, seed=1)
>>> net.set_target(0)
>>> sto = np.tile(np.float32([300.0, -100.0]), (500, 1))  # the hand closes on object 0
>>> out = net.run(sto)                                     # shape (500, 2)
>>> net.reward("auto", 0) in ("pos_known", "neg_known", "all_neg")
True
"""

from . import sim
from ._alsm import (
    MAX_OBJECTS,
    RULE_BACKGROUND_CURRENT,
    RULE_IMPROVED,
    RULE_PAPER,
    Network,
)

__all__ = [
    "Network",
    "sim",
    "MAX_OBJECTS",
    "RULE_PAPER",
    "RULE_IMPROVED",
    "RULE_BACKGROUND_CURRENT",
]
