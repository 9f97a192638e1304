"""What viewers watch: the telemetry WebSocket, the latest FPV frame and the MJPEG stream. A viewer that
leaves (even mid-frame) costs nothing; every stream ends when the server shuts down."""

from __future__ import annotations

import asyncio

from fastapi import APIRouter, HTTPException, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import Response, StreamingResponse

from ...messages import ErrorOut
from ..deps import Backend, Options

router = APIRouter(tags=["streams"])


@router.get("/api/fpv.jpg", responses={200: {"content": {"image/jpeg": {}}}, 503: {"model": ErrorOut}})
async def fpv_jpg(service: Backend):
    fid, frame = service.latest_frame()
    if frame is None:
        fid, frame = await asyncio.to_thread(service.wait_frame, fid, 2.0)
    if frame is None:
        raise HTTPException(status_code=503, detail="no FPV frame yet")
    return Response(frame, media_type="image/jpeg", headers={"X-Frame-Id": str(fid), "Cache-Control": "no-store"})


@router.get("/stream/fpv", responses={200: {"content": {"multipart/x-mixed-replace": {}}}})
async def stream_fpv(request: Request, service: Backend):
    stopping = request.app.state.stopping

    async def frames():
        service.watch(+1)
        last = 0
        try:
            # each part ends with the next boundary at once, and a still image (a paused replay, a hold
            # with no viewer change) is sent again every second: a browser shows a part only once more
            # data follows it, and a proxy keeps a stream open only while bytes flow
            yield b"--frame\r\n"
            while not stopping.is_set() and not await request.is_disconnected():
                fid, frame = await asyncio.to_thread(service.wait_frame, last, 1.0)
                if frame is None:
                    continue
                last = fid
                yield (
                    b"Content-Type: image/jpeg\r\nContent-Length: "
                    + str(len(frame)).encode()
                    + b"\r\nX-Frame-Id: "
                    + str(fid).encode()
                    + b"\r\n\r\n"
                    + frame
                    + b"\r\n--frame\r\n"
                )
        finally:
            service.watch(-1)

    return StreamingResponse(
        frames(), media_type="multipart/x-mixed-replace; boundary=frame", headers={"Cache-Control": "no-store"}
    )


@router.websocket("/ws/telemetry")
async def ws_telemetry(ws: WebSocket, service: Backend, options: Options):
    """messages.Telemetry at telemetry_hz, each new snapshot once."""
    stopping = ws.app.state.stopping
    await ws.accept()
    period = 1.0 / options.telemetry_hz
    last = -1
    loop = asyncio.get_running_loop()
    next_t = loop.time()
    try:
        while not stopping.is_set():
            seq, text = service.snapshot_json()
            if seq != last:
                last = seq
                await ws.send_text(text)
            next_t = max(next_t + period, loop.time() - period)  # a steady rate, no catch-up bursts
            await asyncio.sleep(max(0.0, next_t - loop.time()))
    except (WebSocketDisconnect, RuntimeError, ConnectionError):
        return  # a viewer that leaves costs nothing
