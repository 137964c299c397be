"""AUTOSAR E2E Profile 1 style protection for every abs-hil CAN frame: the CRC and the receive checker.

Layout (E2E Profile 1 default, "CRC offset 0, counter offset 8"), as declared in dbc/abs_hil.dbc:

* ``CHECKSUM``: 8 bits at bit 0, i.e. the whole of byte 0.
* ``COUNTER``: 4 bits at bit 8, i.e. the low nibble of byte 1; an alive counter 0..14 that the
  sender increments by one per frame and wraps 14 -> 0 (Profile 1 never sends 15).

CRC (:func:`crc_of`): CRC-8/SAE-J1850 (poly 0x1D, init 0xFF, no reflection, xorout 0xFF; check value
0x4B for b"123456789"), taken from ``crccheck.crc.Crc8SaeJ1850``, computed as E2E Profile 1 does in
data ID mode BOTH: first over the data ID's low byte, then its high byte (data ID = the 11-bit CAN
id), then over the payload bytes 1..DLC-1 (every byte except the CRC byte). Profile 1 chains
Crc_CalculateCRC8 calls with the previous result as start value, which for SAE J1850 is the same as
one CRC over the concatenation ``[id & 0xFF, id >> 8, data[1], ..., data[DLC-1]]``.

Receive side (:class:`E2EReceiver`, one per consumed message), checked per frame:

* wrong DLC -> ``DLC_ERROR``; bad CRC -> ``CRC_ERROR``; neither touches the counter state;
* first valid frame (and the first valid frame after a timeout) -> ``INITIAL``, accepted;
* counter delta (mod 15) 1 -> ``OK``; 0 -> ``REPEATED``; 2..max_delta_counter -> ``OK_SOME_LOST``
  (``frames_lost`` += delta - 1); larger -> ``WRONG_SEQUENCE``, not accepted, and the receiver
  resynchronises on that counter so the next consecutive frame is ``OK`` again;
* a counter of 15 with a good CRC (never sent by a Profile 1 sender) -> ``WRONG_SEQUENCE`` without
  resynchronising.

Timeout: the data is stale when the age of the last accepted frame exceeds
``timeout_cycles x cycle time`` (as opendbc's CANParser declares a message invalid); before the first
accepted frame the age counts from the first time the receiver was consulted. Each timeout episode is
counted once in ``counts[E2EState.TIMEOUT]``, and the episode ends with the next accepted frame.
"""

from __future__ import annotations

import enum
import functools
from typing import TYPE_CHECKING, Any

from crccheck.crc import Crc8SaeJ1850

if TYPE_CHECKING:  # pragma: no cover - typing only (codec imports this module)
    from abs_hil.bus.codec import Frame

COUNTER_MODULO = 15
"""E2E Profile 1 alive counter runs 0..14."""


@functools.lru_cache(maxsize=None)
def _data_id_state(frame_id: int) -> int:
    """crccheck's internal CRC register after the two data ID bytes (precomputed once per id)."""
    return Crc8SaeJ1850().process((frame_id & 0xFF, (frame_id >> 8) & 0xFF)).value()


def _crc_of_crccheck(frame_id: int, payload_without_crc: bytes | bytearray) -> int:
    """:func:`crc_of` through crccheck's bit loop (8 shifts per byte): the reference the table
    below is built from and tested against (``abs-hil bench`` times both)."""
    return Crc8SaeJ1850(_data_id_state(frame_id)).process(payload_without_crc).final()


# crccheck's own byte step from register r with input byte b is "r ^= b, then 8 shifts with the
# polynomial"; for a CRC without input reflection that is _TABLE[r ^ b], with _TABLE[x] the
# register crccheck leaves after processing one zero byte from state x. The final xor is what
# crccheck's final() applies to a zero register. So the table is crccheck's arithmetic, done once.
if Crc8SaeJ1850.reflect_input() or Crc8SaeJ1850.reflect_output():   # pragma: no cover
    raise ImportError("CRC-8/SAE-J1850 is expected without reflection")
_TABLE = bytes(Crc8SaeJ1850(x).process(b"\x00").value() for x in range(256))
_XOR_OUT = Crc8SaeJ1850(0).final()
_ID_STATE: dict[int, int] = {}


def crc_of(frame_id: int, payload_without_crc: bytes | bytearray) -> int:
    """E2E Profile 1 CRC (data ID mode BOTH, data ID = ``frame_id``) over ``payload_without_crc``.

    ``payload_without_crc`` is the frame's data with the CRC byte (byte 0) left out, i.e.
    ``data[1:]``. Equal to ``Crc8SaeJ1850.calc([id & 0xFF, id >> 8, *payload_without_crc])``; the
    register state after the data ID is cached per id, and each payload byte is one look-up in a
    256-entry table derived from crccheck (8x fewer steps than its bit loop; identical results,
    tests/test_bench.py checks every id and random payloads against :func:`_crc_of_crccheck`).
    """
    r = _ID_STATE.get(frame_id)
    if r is None:
        r = _ID_STATE[frame_id] = _data_id_state(frame_id)
    table = _TABLE
    for b in payload_without_crc:
        r = table[r ^ b]
    return r ^ _XOR_OUT


class E2EState(enum.Enum):
    """Outcome of checking one received frame (plus ``TIMEOUT`` for stale data)."""

    INITIAL = "INITIAL"
    OK = "OK"
    REPEATED = "REPEATED"
    WRONG_SEQUENCE = "WRONG_SEQUENCE"
    OK_SOME_LOST = "OK_SOME_LOST"
    CRC_ERROR = "CRC_ERROR"
    DLC_ERROR = "DLC_ERROR"
    TIMEOUT = "TIMEOUT"

    # Members are singletons compared by identity: hash them by identity too, in C. Enum's own
    # __hash__ is a Python function (the name's hash), and the counts and checks of every frame
    # hash a state several times (measured: half of a frame's E2E check).
    __hash__ = object.__hash__


_ACCEPTED = frozenset((E2EState.INITIAL, E2EState.OK, E2EState.OK_SOME_LOST))
_REJECTED = frozenset((E2EState.CRC_ERROR, E2EState.DLC_ERROR, E2EState.REPEATED, E2EState.WRONG_SEQUENCE))


def counter_step(previous: int, counter: int) -> int:
    """How far the alive counter moved (0..14): 1 for the next frame, 0 for a repeat."""
    return (counter - previous) % COUNTER_MODULO


def accepted(state: E2EState) -> bool:
    """Whether a frame checked as ``state`` carries data that may be used."""
    return state in _ACCEPTED


class E2EReceiver:
    """Receive-side E2E Profile 1 checker and statistics for one consumed message."""

    def __init__(self, name: str, cycle_time_s: float, max_delta_counter: int = 3,
                 timeout_cycles: float = 5.0) -> None:
        if cycle_time_s <= 0:
            raise ValueError(f"{name}: cycle_time_s must be > 0, got {cycle_time_s!r}")
        if not 1 <= max_delta_counter <= COUNTER_MODULO - 1:
            raise ValueError(f"{name}: max_delta_counter must be in 1..{COUNTER_MODULO - 1}, "
                             f"got {max_delta_counter!r}")
        if timeout_cycles <= 0:
            raise ValueError(f"{name}: timeout_cycles must be > 0, got {timeout_cycles!r}")
        self.name = name
        self.cycle_time_s = float(cycle_time_s)
        self.max_delta_counter = int(max_delta_counter)
        self.timeout_cycles = float(timeout_cycles)
        self.timeout_s = self.timeout_cycles * self.cycle_time_s
        self.counts: dict[E2EState, int] = {state: 0 for state in E2EState}
        self.frames_lost = 0
        self.rejected = 0     # crc_errors + seq_errors, kept as one number: a node asks for it every cycle
        self.last_accepted_s: float | None = None
        self.last_state: E2EState | None = None
        self._last_counter: int | None = None
        self._armed_s: float | None = None   # first time consulted: timeout reference before any frame
        self._in_timeout = False

    # -- per frame ---------------------------------------------------------------------------
    def check(self, frame: Frame, now_s: float) -> E2EState:
        """Check one received frame of this message at time ``now_s``; returns its state."""
        if frame.name != self.name:
            raise ValueError(f"E2EReceiver for {self.name} given a {frame.name} frame")
        self.timed_out(now_s)   # close (and count) a timeout episode the caller did not poll for
        if not frame.dlc_ok:
            state = E2EState.DLC_ERROR
        elif not frame.crc_ok:
            state = E2EState.CRC_ERROR
        else:
            counter = frame.counter
            if not 0 <= counter < COUNTER_MODULO:
                state = E2EState.WRONG_SEQUENCE          # 15 is never sent: no resync on it
            elif self._last_counter is None or self._in_timeout:
                state = E2EState.INITIAL
            else:
                delta = counter_step(self._last_counter, counter)
                if delta == 1:
                    state = E2EState.OK
                elif delta == 0:
                    state = E2EState.REPEATED
                elif delta <= self.max_delta_counter:
                    state = E2EState.OK_SOME_LOST
                    self.frames_lost += delta - 1
                else:
                    state = E2EState.WRONG_SEQUENCE
                    self._last_counter = counter          # resync on the new sequence
            if state in _ACCEPTED:
                self._last_counter = counter
                self.last_accepted_s = now_s
                self._in_timeout = False
        self.counts[state] += 1
        if state in _REJECTED:
            self.rejected += 1
        self.last_state = state
        return state

    accepted = staticmethod(accepted)

    # -- timeout -----------------------------------------------------------------------------
    def timed_out(self, now_s: float, not_before_s: float | None = None) -> bool:
        """Whether the last accepted frame is older than ``timeout_cycles`` cycles at ``now_s``.

        ``not_before_s``: the receiver itself was not running before this instant (a stall), so the
        age counts from there at the most.
        """
        if self._armed_s is None:
            self._armed_s = now_s
        reference = self.last_accepted_s if self.last_accepted_s is not None else self._armed_s
        if not_before_s is not None:
            reference = max(reference, not_before_s)
        if now_s - reference > self.timeout_s:
            if not self._in_timeout:
                self._in_timeout = True
                self.counts[E2EState.TIMEOUT] += 1
            return True
        return False

    # -- statistics ----------------------------------------------------------------------------
    @property
    def crc_errors(self) -> int:
        """Corrupt frames: CRC errors plus DLC errors (the node status ``E2E_CRC_ERRORS``)."""
        return self.counts[E2EState.CRC_ERROR] + self.counts[E2EState.DLC_ERROR]

    @property
    def seq_errors(self) -> int:
        """Repeated plus wrong-sequence frames (the node status ``E2E_SEQ_ERRORS``)."""
        return self.counts[E2EState.REPEATED] + self.counts[E2EState.WRONG_SEQUENCE]

    @property
    def timeouts(self) -> int:
        """Timeout episodes (the node status ``E2E_TIMEOUTS``)."""
        return self.counts[E2EState.TIMEOUT]

    def stats(self) -> dict[str, Any]:
        """Plain data for JSON: counts by state name, frames lost, last accepted time."""
        return {
            "name": self.name,
            "counts": {state.name: n for state, n in self.counts.items()},
            "frames_lost": self.frames_lost,
            "last_accepted_s": self.last_accepted_s,
        }

    def __repr__(self) -> str:
        return (f"E2EReceiver({self.name!r}, last_state={self.last_state}, "
                f"frames_lost={self.frames_lost})")
