"""Reading flight records back: whole files and the partial ones a killed process leaves.

A file that was closed has a footer and a summary; one cut short (SIGKILL, power loss) ends inside the
chunk that was being written. Both are read the same way, linearly with the ``mcap`` library's stream
reader, stopping at the first record that is incomplete: everything flushed before it is kept.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from mcap.decoder import DecoderFactory
from mcap.records import Channel, Footer, Message, Metadata, Schema
from mcap.stream_reader import StreamReader


class RecordError(ValueError):
    """A file that is not a flight record (or not an MCAP file at all)."""


class JsonDecoderFactory(DecoderFactory):
    """The mcap reader's decoder for the JSON channels (the protobuf ones use mcap_protobuf's)."""

    def decoder_for(self, message_encoding: str, schema: Schema | None):
        if message_encoding == "json":
            return lambda data: json.loads(data)
        return None


def decoder_factories() -> list[DecoderFactory]:
    from mcap_protobuf.decoder import DecoderFactory as ProtobufDecoderFactory

    return [JsonDecoderFactory(), ProtobufDecoderFactory()]


@dataclass
class FlightRecord:
    path: Path
    complete: bool  # the file was closed (footer written); False for one cut short
    metadata: dict[str, dict[str, str]] = field(default_factory=dict)
    messages: dict[str, list[tuple[float, object]]] = field(default_factory=dict)  # topic -> [(t_s, decoded)]
    error: str = ""  # why reading stopped early, for a partial file

    def count(self, topic: str) -> int:
        return len(self.messages.get(topic, []))

    @property
    def info(self) -> dict:
        msgs = self.messages.get("/scene/info")
        if not msgs:
            raise RecordError(f"{self.path} holds no /scene/info message: it is not a vlmppi flight record")
        return msgs[0][1]

    @property
    def outcome(self) -> dict | None:
        m = self.metadata.get("vlmppi.outcome")
        return None if m is None else {k: json.loads(v) for k, v in m.items()}

    @property
    def duration_s(self) -> float:
        tel = self.messages.get("/telemetry")
        return float(tel[-1][0]) if tel else 0.0


def read_record(path: Path | str, topics: set[str] | None = None) -> FlightRecord:
    """Every message (or those of ``topics``) decoded, times in seconds from the flight's start."""
    path = Path(path)
    if not path.is_file():
        raise RecordError(f"no such flight record: {path}")
    rec = FlightRecord(path=path, complete=False)
    schemas: dict[int, Schema] = {}
    channels: dict[int, Channel] = {}
    decoders: dict[int, object] = {}
    factories = decoder_factories()
    t0_ns = None
    pending: list[tuple[str, int, object]] = []
    with path.open("rb") as f:
        head = f.read(8)
        if head != b"\x89MCAP0\r\n":
            raise RecordError(f"{path} is not an MCAP file")
        f.seek(0)
        try:
            for r in StreamReader(f, skip_magic=False).records:
                if isinstance(r, Schema):
                    schemas[r.id] = r
                elif isinstance(r, Channel):
                    channels[r.id] = r
                elif isinstance(r, Metadata):
                    rec.metadata[r.name] = dict(r.metadata)
                elif isinstance(r, Footer):
                    rec.complete = True
                elif isinstance(r, Message):
                    ch = channels[r.channel_id]
                    if topics is not None and ch.topic not in topics and ch.topic != "/scene/info":
                        continue
                    dec = decoders.get(r.channel_id)
                    if dec is None:
                        dec = decoders[r.channel_id] = _decoder(factories, ch, schemas.get(ch.schema_id))
                    value = dec(r.data)
                    if ch.topic == "/scene/info" and t0_ns is None:
                        t0_ns = int(value["t0_ns"])
                    pending.append((ch.topic, r.log_time, value))
        except Exception as e:  # the chunk being written when the process died: keep what came before
            rec.error = f"{type(e).__name__}: {e}"
    if t0_ns is None:
        t0_ns = min((lt for _, lt, _ in pending), default=0)
    for topic, lt, value in sorted(pending, key=lambda x: x[1]):
        rec.messages.setdefault(topic, []).append(((lt - t0_ns) / 1e9, value))
    return rec


def _decoder(factories, channel: Channel, schema: Schema | None):
    for fac in factories:
        d = fac.decoder_for(channel.message_encoding, schema)
        if d is not None:
            return d
    return lambda data: data


def run_summary(path: Path) -> dict:
    """One line of `vlmppi runs`: scene, start, duration, modes, outcome (or why there is none)."""
    rec = read_record(path, topics={"/telemetry"})
    meta = rec.metadata.get("vlmppi.flight", {})
    tel = [m for _, m in rec.messages.get("/telemetry", [])]
    out = rec.outcome
    modes = out["modes"] if out and out.get("modes") else sorted({m["mode"] for m in tel})
    if out:
        outcome = out.get("outcome")
    elif rec.complete:
        outcome = "unfinished"
    else:
        outcome = "cut short (process killed?)"
    return {
        "path": str(path),
        "scene": meta.get("scene") or rec.info.get("name"),
        "kind": meta.get("kind", ""),
        "started": meta.get("started", ""),
        "duration_s": round(rec.duration_s, 2),
        "modes": modes,
        "outcome": outcome,
        "complete": rec.complete,
        "bytes": path.stat().st_size,
    }


def list_runs(root: Path) -> list[dict]:
    root = Path(root)
    out = []
    for p in sorted(root.rglob("*.mcap")) if root.is_dir() else []:
        try:
            out.append(run_summary(p))
        except RecordError as e:
            out.append(
                {
                    "path": str(p),
                    "scene": "",
                    "kind": "",
                    "started": "",
                    "duration_s": 0.0,
                    "modes": [],
                    "outcome": f"unreadable: {e}",
                    "complete": False,
                    "bytes": p.stat().st_size,
                }
            )
    return out
