"""Write examples/paper_motion.csv: the paper's slow motion, quantised.

The reference motion of section 4 (``q = A (1 - cos(0.5 pi t))``, A = 3 mrad,
8 s) sampled at 1 kHz by the paper's 1,024,000-pulse encoder, with the true
position and velocity beside the counts. Deterministic: run it again and the
file is the same. Usage: ``python scripts/make_example_log.py``.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from encoder_ctrl import Encoder
from encoder_ctrl.preset import PAPER


def main() -> None:
    period = PAPER["period"]
    amplitude = PAPER["reference_amplitude"]
    omega = PAPER["reference_angular_frequency"]
    n = round(PAPER["duration"] / period) + 1
    t = np.arange(n) * period
    position = amplitude * (1.0 - np.cos(omega * t))
    velocity = amplitude * omega * np.sin(omega * t)
    counts = Encoder(PAPER["pulses_per_rev"]).counts(position)
    table = np.empty(
        n, dtype=[("time", "f8"), ("position", "f8"), ("velocity", "f8"), ("count", "i8")]
    )
    table["time"], table["position"], table["velocity"], table["count"] = (
        t,
        position,
        velocity,
        counts,
    )
    out = Path(__file__).resolve().parents[1] / "examples" / "paper_motion.csv"
    np.savetxt(
        out,
        table,
        fmt=["%.3f", "%.12e", "%.12e", "%d"],
        delimiter=",",
        header="time,position,velocity,count",
        comments="",
    )
    print(f"wrote {out} ({n} samples)")


if __name__ == "__main__":
    main()
