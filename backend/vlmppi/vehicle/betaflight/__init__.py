"""Betaflight flight controllers over MSP: a real drone (BetaflightVehicle) or the SITL firmware flying
MuJoCo's quadrotor (BetaflightSitlVehicle, in sim/betaflight_sitl.py)."""
