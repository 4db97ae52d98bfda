"""The simulator's arm world and the paper's experiments (the ``alsm-sim`` command).

``run`` is one run of ``alsm-sim run``, ``reproduce`` the sweep of ``alsm-sim reproduce``;
both call the simulator's own library code, so a record here is the ``run`` object that
``alsm-sim run --json`` prints for the same arguments, number for number.
"""

from ._alsm import sim_reproduce as reproduce
from ._alsm import sim_run as run

__all__ = ["run", "reproduce"]
