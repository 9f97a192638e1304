"""The Vehicle interface the loop talks to; the MuJoCo vehicle is one implementation, MAVLink another."""

from .base import RealVehicle, Vehicle, VehicleError, VehicleState, VehicleStatus

__all__ = ["RealVehicle", "Vehicle", "VehicleError", "VehicleState", "VehicleStatus"]
