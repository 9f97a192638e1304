"""Control: the position-yaw PID tracker (any Vehicle) and the flight controller inside the sim."""

from .flight_controller import FlightController
from .pid import PidTracker

__all__ = ["FlightController", "PidTracker"]
