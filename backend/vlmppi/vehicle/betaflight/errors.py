"""The errors that mean "this Betaflight vehicle cannot fly now", each with a message for the operator."""

from .firmware import FirmwareUnavailable
from .msp import MspError
from .sitl import SitlError
from .vehicle import VehicleError

VEHICLE_START_ERRORS = (FirmwareUnavailable, MspError, SitlError, VehicleError)
