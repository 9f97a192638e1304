"""One APIRouter per resource: mission, modes, commands, streams, replay."""
