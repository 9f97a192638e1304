"""The Vehicle interface the loop talks to; the MuJoCo vehicle is one implementation."""

from .base import Vehicle, VehicleState

__all__ = ["Vehicle", "VehicleState"]
