"""The operator console's server: FastAPI (REST, WebSocket, FPV stream) and the viser 3D bridge."""
