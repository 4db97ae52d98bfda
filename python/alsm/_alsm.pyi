"""Type stubs of the extension module ``alsm._alsm`` (see ``alsm``)."""

from os import PathLike
from typing import Any, Literal, Optional, Sequence, Tuple, Union

import numpy as np
import numpy.typing as npt

MAX_OBJECTS: int
"""The most objects a network takes (8)."""
RULE_PAPER: int
"""The paper-faithful rule: no option (0)."""
RULE_IMPROVED: int
"""The rule options of the ``improved`` profile, as a bit set."""
RULE_BACKGROUND_CURRENT: int
"""The background-current bit (1 << 7): Izhikevich's random current to every neuron each step."""

Setting = Union[int, str]
"""A Table I setting: its index 0..6, or its name ("R0".."R6", "L0".."L6")."""
RewardKind = Literal["pos_known", "neg_known", "all_neg", "auto"]
AppliedReward = Literal["pos_known", "neg_known", "all_neg"]

class Network:
    """An adaptive Liquid State Machine with one STO input and one output per object.

    ``profile`` is "paper" (R6, L6, the paper's rule) or "improved" (R0, L6, the improved
    rule options); ``arithmetic`` is "f32" or "fixed" (the integer model). Every other
    keyword is a field of the core's ``Config``, checked by the core. Every refused call
    raises ``ValueError`` and leaves the network as it was.
    """

    def __init__(
        self,
        n_objects: int = 2,
        seed: int = 1,
        profile: Literal["paper", "improved"] = "paper",
        arithmetic: Literal["f32", "fixed"] = "f32",
        *,
        lr: Optional[Setting] = None,
        cl: Optional[Setting] = None,
        tf: Optional[int] = None,
        eta: Optional[float] = None,
        charge_unit: Optional[float] = None,
        inhibitory_ratio: Optional[float] = None,
        spectral_radius: Optional[float] = None,
        recurrent_gain: Optional[float] = None,
        input_gain: Optional[float] = None,
        readout_init: Optional[float] = None,
        rule: Optional[int] = None,
    ) -> None: ...
    @property
    def n_objects(self) -> int:
        """The number of objects: inputs per step and outputs."""
    @property
    def arithmetic(self) -> Literal["f32", "fixed"]:
        """Either "f32" or "fixed"."""
    @property
    def target(self) -> Optional[int]:
        """The correct object while learning, or None (testing)."""
    def config(self) -> dict[str, Any]:
        """The configuration as the keywords of ``Network(...)``."""
    def set_target(self, object: Optional[int]) -> None:
        """Sets the correct object while learning, or None for testing."""
    def step(self, sto: npt.ArrayLike) -> None:
        """One 1 ms step with one STO value per object (shape ``(n_objects,)``)."""
    def run(self, sto: npt.ArrayLike) -> npt.NDArray[np.float32]:
        """T steps in one call: ``sto`` of shape ``(T, n_objects)``; OUT after each step."""
    def reward(self, kind: RewardKind, object: Optional[int] = None) -> AppliedReward:
        """Applies a reward (eq. 4) and resets OUT; returns the kind applied."""
    def clear_outputs(self) -> None:
        """Sets OUT to 0 without learning."""
    def predict(self) -> Tuple[int, float]:
        """(argmax(OUT), Omega(OUT) in [0, 100])."""
    def outputs(self) -> npt.NDArray[np.float32]:
        """OUT since the last reward, shape ``(n_objects,)``."""
    def stats(self) -> dict[str, Union[int, float]]:
        """Counters and the adaptive values in force."""
    def checksum(self) -> int:
        """A 32-bit checksum of every learned and dynamic value."""
    def save(self) -> bytes:
        """The learned state as the core's CRC-checked blob."""
    @staticmethod
    def load(blob: bytes) -> "Network":
        """The network a blob from ``save`` holds; ValueError if it is refused."""

def sim_run(
    setting: str,
    seed: int = 1,
    profile: Literal["paper", "improved"] = "paper",
    lr: Optional[Setting] = None,
    cl: Optional[Setting] = None,
    rule: Optional[int] = None,
    rep: int = 0,
    network_seed: Optional[int] = None,
    learn_secs: float = 180.0,
    test_secs: float = 30.0,
    config: Union[str, "PathLike[str]", None] = None,
) -> dict[str, Any]:
    """One run of ``alsm-sim run``; its record (the ``run`` object of ``--json``)."""

def sim_reproduce(
    settings: Union[str, Sequence[str], None] = None,
    reps: int = 3,
    seed: int = 1,
    profile: Literal["paper", "improved"] = "paper",
    learn_secs: float = 180.0,
    test_secs: float = 30.0,
    threads: Optional[int] = None,
    out: Union[str, "PathLike[str]", None] = None,
    progress: bool = True,
    config: Union[str, "PathLike[str]", None] = None,
) -> list[dict[str, Any]]:
    """The sweep of ``alsm-sim reproduce``; the records in grid order.

    Ctrl-C stops it: the runs in flight finish, none other starts, no report is written,
    and ``KeyboardInterrupt`` is raised."""
