"""Asynchronous, latency-compensated mode selection (paper III-A).

At each query the scheduler estimates the selector's latency L (running mean of measured ones),
predicts the state at t + L along the trajectory being flown, plans every mode's candidate from it, draws
them on the current FPV frame and asks the selector in a worker thread. The planner and PID keep
flying the last selected mode meanwhile. The answer takes effect at t_query + L in the loop's time:
the synthetic latency for the offline selector, the measured one for the others (under SimClock the
loop waits for a slow answer rather than run past it), so a headless run behaves like a real one.
"""

from __future__ import annotations

import sys
import threading
import time
from concurrent.futures import Future, ThreadPoolExecutor
from dataclasses import dataclass

import numpy as np

from ..config import GroundingConfig
from ..messages import Decision
from ..modes import MODES
from .camera import PinholeCamera
from .overlay import encode_jpeg, fpv_overlay
from .prompt import selection_prompt
from .selectors.base import Candidates, Choice, Selector, SelectorError


class InstructionError(ValueError):
    """An instruction refused before it reaches the selector (empty, too long)."""


def check_instruction(text: str, max_chars: int) -> str:
    if text is None or not str(text).strip():
        raise InstructionError('the instruction is empty: say what the drone should do, e.g. "keep to the right"')
    text = " ".join(str(text).split())
    if len(text) > max_chars:
        raise InstructionError(f"the instruction has {len(text)} characters; the limit is {max_chars}")
    return text


@dataclass
class QueryFrame:
    """What was shown to the selector: kept for the console and the flight record."""

    t: float
    overlay: np.ndarray | None
    jpeg: bytes | None
    prompt: str
    candidates: Candidates


class GroundingScheduler:
    def __init__(
        self,
        cfg: GroundingConfig,
        selector: Selector,
        camera: PinholeCamera,
        sim_time: bool = True,
        line_width: int = 4,
        always_render: bool = False,
    ):
        self.cfg = cfg
        self.selector = selector
        self.camera = camera
        self.sim_time = sim_time
        self.line_width = line_width
        self.always_render = always_render
        self.instruction: str | None = None
        self._instruction_changed = False
        self._settled = False  # the instruction was answered "fits no mode": not asked again until it changes
        self._pending: tuple[Decision, Future, float] | None = None  # decision, future, wall time sent
        self._last_query_t: float | None = None
        self.latencies: list[float] = []
        self.failures_in_row = 0
        self.decisions: list[Decision] = []
        self.last_frame: QueryFrame | None = None
        self._pool = ThreadPoolExecutor(max_workers=1, thread_name_prefix="selector", initializer=_one_torch_thread)
        self._lock = threading.Lock()

    # --- operator side --------------------------------------------------------------------------

    def set_instruction(self, text: str) -> str:
        text = check_instruction(text, self.cfg.instruction_max_chars)
        with self._lock:
            self.instruction = text
            self._instruction_changed = True
        return text

    @property
    def latency_estimate_s(self) -> float:
        if self.selector.name == "offline":
            return self.cfg.offline.latency_s
        return float(np.mean(self.latencies)) if self.latencies else self.cfg.latency_prior_s

    @property
    def pending(self) -> bool:
        return self._pending is not None

    @property
    def holding(self) -> bool:
        return self.failures_in_row >= self.cfg.max_consecutive_failures

    def clear_hold(self) -> None:
        self.failures_in_row = 0

    def request_query(self) -> None:
        """Ask again at the next opportunity (the menu of modes changed, or the lock was released)."""
        with self._lock:
            if self.instruction is not None:
                self._instruction_changed = True

    # --- loop side ------------------------------------------------------------------------------

    def due(self, t: float) -> bool:
        """A new query is due: a new instruction, or requery_s since the last one (none pending)."""
        if self.instruction is None or self._pending is not None:
            return False
        if self._settled and not self._instruction_changed:
            return False
        return self._instruction_changed or self._last_query_t is None or t - self._last_query_t >= self.cfg.requery_s

    def query(
        self,
        t: float,
        candidates: Candidates,
        image: np.ndarray | None,
        R_WB: np.ndarray,
        t_WB: np.ndarray,
        predicted_state: np.ndarray,
        current_mode: int,
        depth: np.ndarray | None = None,
    ) -> Decision:
        """Ask the selector about ``candidates`` (planned from ``predicted_state``) in the background.
        ``depth`` (the FPV depth image, metres) hides candidates behind nearer surfaces on the overlay."""
        with self._lock:
            instruction = self.instruction
            self._instruction_changed = False
            self._settled = False
        available = candidates.available
        prompt = selection_prompt(
            instruction,
            available,
            history=self.instruction_history(instruction),
            flown=current_mode,
            notes=getattr(candidates, "notes", None),
        )
        overlay = jpeg = None
        if image is not None:
            cand = {k: candidates.states[k, :, 0:3] for k in range(len(candidates.states))}
            feas = {k: bool(candidates.feasible[k]) for k in cand}
            overlay = fpv_overlay(
                image, cand, feas, R_WB, t_WB, self.camera, self.line_width, highlight=current_mode, depth=depth
            )
            if self.selector.reads_image:
                jpeg = encode_jpeg(overlay)
        self.last_frame = QueryFrame(t=t, overlay=overlay, jpeg=jpeg, prompt=prompt, candidates=candidates)
        d = Decision(
            t_query=t,
            instruction=instruction,
            selector=self.selector.name,
            predicted_state=[round(float(x), 4) for x in predicted_state],
            available=available,
            prompt=prompt,
        )
        self.decisions.append(d)
        fut = self._pool.submit(self.selector.select, jpeg, instruction, candidates, prompt)
        self._pending = (d, fut, time.monotonic())
        self._last_query_t = t
        return d

    def instruction_history(self, current: str | None = None) -> list[tuple[float, str]]:
        """Earlier instructions [(t first asked, text)], oldest first, without a trailing ``current``."""
        out: list[tuple[float, str]] = []
        for d in self.decisions:
            if not out or out[-1][1] != d.instruction:
                out.append((d.t_query, d.instruction))
        if out and out[-1][1] == current:
            out.pop()
        return out

    def poll(self, t: float) -> Decision | None:
        """The decision whose time has come (applied now), or None. Under sim time, blocks for an answer
        that is late in wall time rather than let the loop run past its arrival."""
        if self._pending is None:
            return None
        d, fut, sent = self._pending
        waited_long_enough = self.selector.name == "offline" or t - d.t_query >= time.monotonic() - sent
        if self.sim_time and not fut.done() and waited_long_enough:
            _wait(fut, self.cfg.timeout_s + 1.0)
        if not fut.done():
            return None
        latency = self._latency_of(fut, sent)
        if t < d.t_query + latency:
            return None
        self._pending = None
        self._finish(d, fut, latency, t)
        return d

    def _latency_of(self, fut: Future, sent: float) -> float:
        if self.selector.name == "offline":
            return self.cfg.offline.latency_s
        try:
            return float(fut.result().latency_s)
        except Exception:
            return time.monotonic() - sent if not self.sim_time else 0.0

    def _finish(self, d: Decision, fut: Future, latency: float, t: float) -> None:
        d.t_applied = t
        d.latency_s = round(latency, 4)
        try:
            choice: Choice = fut.result()
        except SelectorError as e:
            d.outcome, d.reason = e.cause, str(e)
        except Exception as e:  # a bug or an SDK surprise: reported like any failure, the flight goes on
            d.outcome, d.reason = "error", f"{type(e).__name__}: {e}"
        else:
            d.outcome, d.index, d.key, d.reason = "ok", choice.index, MODES[choice.index].key, choice.reason
            if self.selector.name != "offline":
                self.latencies.append(latency)
        if d.outcome == "ok":
            self.failures_in_row = 0
        elif d.outcome != "no_match":  # an instruction that fits no mode is not the selector failing
            self.failures_in_row += 1
        self._settled = d.outcome == "no_match"

    def close(self) -> None:
        self._pool.shutdown(wait=False, cancel_futures=True)


def _one_torch_thread() -> None:
    """A thread that runs torch (the offline selector's encoder) gets an OpenMP team of its own; with
    two threads it spins against the planner's team for the rest of the process (measured here:
    the planner's step went from 3.7 ms to 11 ms). One thread for the selector keeps the planner's two.
    Only where torch is loaded already (the offline selector's encoder loads it): importing it here
    would cost a network selector, next to the fused planner, seconds of its first answer."""
    torch = sys.modules.get("torch")
    if torch is not None:
        torch.set_num_threads(1)


def _wait(fut: Future, timeout: float) -> None:
    try:
        fut.result(timeout=timeout)
    except Exception:
        pass
