"""Exact (sharp-interface) reference solutions used to validate the phase-field simulator."""

from .plate import PlateBridge, bridge_sphere_plate
from .young_laplace import (
    BridgeNotResolvedError,
    BridgeSolution,
    NoBridgeError,
    bridge_fixed_pressure,
    bridge_fixed_pressure_all,
    bridge_fixed_volume,
    rupture_gap,
)

__all__ = [
    "BridgeNotResolvedError",
    "BridgeSolution",
    "NoBridgeError",
    "PlateBridge",
    "bridge_fixed_pressure",
    "bridge_fixed_pressure_all",
    "bridge_fixed_volume",
    "bridge_sphere_plate",
    "rupture_gap",
]
