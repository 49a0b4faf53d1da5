"""The whole 1 kHz loop: encoder -> estimator -> controller -> plant.

Timing (SPEC section 6): control step ``k`` at ``t_k = k T`` reads ``c(k)``
from the plant's position, sets ``theta = c(k) R``, estimates ``v``,
evaluates the control law with ``q = theta``, ``qd = v`` against the
reference at ``t_k``, and holds ``tau`` over ``[t_k, t_k + T)`` while the
plant integrates. The core builds the whole loop from one configuration
(:class:`SimConfig`, handed across once); everything per step runs in Rust,
and ``run()`` releases the GIL and hands the columns to numpy without copies.

The configuration lives in :mod:`encoder_ctrl.config` and the results in
:mod:`encoder_ctrl.results`; both are importable from here as before.
"""

from __future__ import annotations

from typing import cast

import numpy as np

from encoder_ctrl import _core
from encoder_ctrl.config import (
    ControllerConfig,
    EncoderConfig,
    EstimatorConfig,
    FlexibleConfig,
    FrictionConfig,
    PlantConfig,
    ReferenceConfig,
    SimConfig,
)
from encoder_ctrl.results import SimResult

__all__ = [
    "ControllerConfig",
    "EncoderConfig",
    "EstimatorConfig",
    "FlexibleConfig",
    "FrictionConfig",
    "PlantConfig",
    "ReferenceConfig",
    "SimConfig",
    "SimResult",
    "Simulation",
    "StepRecord",
    "simulate",
]

StepRecord = _core.StepRecord


class Simulation(_core.Simulation):
    """The closed loop of a :class:`SimConfig`, stepped from Python.

    ``step()`` runs one control step and returns a :class:`StepRecord`;
    ``run(steps=...)`` or ``run(seconds=...)`` runs many in Rust (GIL
    released) and returns a :class:`SimResult`, continuing from the present
    state. ``step()`` in a loop and ``run()`` give identical arrays.
    """

    _config: SimConfig

    def __new__(cls, config: SimConfig | None = None) -> Simulation:
        config = SimConfig.paper() if config is None else config
        if not isinstance(config, SimConfig):
            raise TypeError(f"Simulation: config must be a SimConfig, got {type(config).__name__}")
        self = cast(Simulation, super().__new__(cls, config.to_dict()))
        self._config = config
        return self

    def __init__(self, config: SimConfig | None = None) -> None:
        pass

    @property
    def config(self) -> SimConfig:
        return self._config

    def run(self, *, steps: int | None = None, seconds: float | None = None) -> SimResult:
        """Run ``steps`` control steps, or ``round(seconds / T)`` of them.

        Give exactly one of ``steps`` (int >= 0) and ``seconds`` (>= 0).
        """
        if (steps is None) == (seconds is None):
            raise ValueError(
                "Simulation.run: give exactly one of steps and seconds, got "
                + ("both" if steps is not None else "neither")
            )
        if steps is not None:
            if not isinstance(steps, (int, np.integer)) or isinstance(steps, bool):
                raise TypeError(f"Simulation.run: steps must be an int, got {steps!r}")
            n = self._steps(int(steps))  # the core checks the range
        else:
            n = self._steps_for(float(cast(float, seconds)))
        return SimResult(self._run(n), self.resolution, self.period)


def simulate(config: SimConfig | None = None) -> SimResult:
    """Run ``config`` (default: the paper preset) for ``config.duration`` seconds."""
    sim = Simulation(config)
    return sim.run(seconds=sim.config.duration)
