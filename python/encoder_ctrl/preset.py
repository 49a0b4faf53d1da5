"""The paper preset.

The values live in the Rust core (``rust/preset.rs``), the project's single
source of truth; this module only exposes them read-only.
"""

from __future__ import annotations

from types import MappingProxyType
from typing import Any

from encoder_ctrl import _core

__all__ = ["PAPER"]

#: Every default of the paper's experiment, read from the core.
PAPER: MappingProxyType[str, Any] = MappingProxyType(_core.paper_preset())
