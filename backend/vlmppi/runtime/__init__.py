"""Runtime: clocks and the mission loop that composes world, planning, control and a vehicle."""
