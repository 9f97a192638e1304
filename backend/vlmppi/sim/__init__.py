"""MuJoCo simulation: the quadrotor model attached to a scene, its flight controller, stepping."""
