"""``PropulsionConfig``: a config of the conventional side alone (hull:, water:, planing:,
propeller:, and vessel: for the displacement), for ``vibroopt resistance`` / ``propeller``."""
from __future__ import annotations

from typing import Optional

from .hull import HullConfig, PropulsionSections, WaterConfig
from .sections import VesselConfig


class PropulsionConfig(PropulsionSections):
    """A config for ``vibroopt resistance`` / ``propeller`` without the design sections:
    ``hull:`` required, ``vessel.mass`` optional (for the displacement)."""

    vessel: Optional[VesselConfig] = None
    hull: HullConfig
    water: WaterConfig = WaterConfig()


__all__ = ["PropulsionConfig"]
