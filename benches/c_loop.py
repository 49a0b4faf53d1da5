"""The C loop every throughput figure is a ratio to, measured in the same run.

``benches/c_reference/closed_loop.c`` (the paper's control step with RK4 on
10 sub-steps, gcc -O3) is built once into a temporary directory and run; its
"fastest" and "mean" ns per step are read from its output. Import it from a
script in ``benches/`` (``from c_loop import c_loop_ns``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
import tempfile
from pathlib import Path

SOURCE = Path(__file__).parent / "c_reference" / "closed_loop.c"
_BUILT: dict[str, Path] = {}


def _binary() -> Path:
    if "exe" not in _BUILT:
        cc = shutil.which("gcc") or shutil.which("cc")
        if cc is None:
            raise SystemExit("c_loop: no C compiler (gcc or cc) to build the reference C loop")
        out = Path(tempfile.mkdtemp(prefix="encoder_ctrl_c_loop_")) / "closed_loop"
        subprocess.run([cc, "-O3", "-o", str(out), str(SOURCE), "-lm"], check=True)
        _BUILT["exe"] = out
    return _BUILT["exe"]


def c_loop_ns(substeps: int = 10) -> dict[str, float]:
    """ns per control step of the C loop (``fastest`` and ``mean`` of its
    200 repetitions of the 8 s experiment) and its RMS error in counts."""
    text = subprocess.run(
        [str(_binary()), str(substeps)], check=True, capture_output=True, text=True
    ).stdout
    m = re.search(r"fastest\s+([\d.]+) ns/step, mean\s+([\d.]+) \(RMS error ([\d.]+)", text)
    if m is None:
        raise SystemExit(f"c_loop: unexpected output of the C loop: {text!r}")
    fastest, mean, rms = (float(g) for g in m.groups())
    if abs(rms - 10.28) > 0.01:
        raise SystemExit(f"c_loop: the C loop's RMS error is {rms} counts, not the paper's 10.28")
    return {"fastest_ns": fastest, "mean_ns": mean, "rms_counts": rms}
