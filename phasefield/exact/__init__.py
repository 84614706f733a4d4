"""Exact (sharp-interface) reference solutions used to validate the phase-field simulator."""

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
    "bridge_fixed_pressure",
    "bridge_fixed_pressure_all",
    "bridge_fixed_volume",
    "rupture_gap",
]
