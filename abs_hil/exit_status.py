"""The exit statuses of `abs-hil`, of the node processes and of the scripts that wrap a command.

Each member carries its one-line meaning (`.doc`): docs/exit-statuses.md is generated from these
classes (`make keys`), so a new status, or a changed meaning, is a change here.
"""

from __future__ import annotations

from enum import IntEnum


class DocumentedStatus(IntEnum):
    """An exit status with its one-line meaning: `NAME = value, "meaning"`."""

    doc: str

    def __new__(cls, value: int, doc: str) -> DocumentedStatus:
        member = int.__new__(cls, value)
        member._value_ = value
        member.doc = doc
        return member

    def __str__(self) -> str:      # the number, as on Python 3.11+, also in messages on 3.10
        return str(int(self))


class ExitStatus(DocumentedStatus):
    """What `abs-hil` returns, every subcommand alike (an unknown option or subcommand, argparse's own
    refusal, is 2 too)."""

    OK = 0, "done: the landings stopped, every fault row passed, the figures or tables are written"
    RESULT_FAILED = 1, ("it ran and its result fails: a landing not stopped by `plant.max_time_s` (`sim`, `run`, "
                        "`compare`), a fault row that did not pass (`faults`), a bus replay off the engine "
                        "(`campaign --replay`)")
    BAD_INPUT = 2, ("refused in one line, before a landing: a bad scenario, key, value, option, DBC, bus or "
                    "run folder; or `clock.time_scale: auto` could not calibrate (a burst that failed gives "
                    "its own status)")
    NODE_DIED = 3, "a node process failed (its exit status and last line are in the reason); the run is incomplete"
    WALL_TIME_EXCEEDED = 4, ("the run outlasted its wall-time budget (`clock.startup_timeout_s` + 5 x "
                             "`plant.max_time_s` / time scale + 60 s)")
    REALTIME_NOT_HELD = 5, "real time not held: a node overran (`clock.overrun_policy: stop`); its line names it"
    RECORDER_LOST_FRAMES = 6, "the recorder lost frames: `bus.log` is incomplete, and so is the run"
    LATE_START = 7, ("start-up failure: a node was late for its first real-time cycle (its line names it), "
                     "not an overrun")
    SIGINT = 130, "interrupted by SIGINT (Ctrl-C): what had landed is written, marked incomplete or interrupted"
    SIGTERM = 143, "ended by SIGTERM: what had landed is written, marked incomplete or interrupted"


class NodeExit(DocumentedStatus):
    """What a node process (`python -m plant_node`, `controller_node`, `actuator_node`) returns.
    `abs-hil run` makes a node's failure its own status: a node's 4 its 5, a 6 whose line says the
    node was late for its first cycle its 7, any other its 3."""

    OK = 0, "its loop ended as a landing ends: stopped, `plant.max_time_s`, the plant's `--cycles`, a signal"
    UNPLANNED_END = 1, "its loop ended otherwise (a defect: its statistics say the `exit_reason`)"
    BAD_INPUT = 2, "refused in one line: a bad scenario, key, value, option, DBC or bus"
    PEER_LOST = 3, "a peer never came up, or a lock-step frame never arrived"
    REALTIME_NOT_HELD = 4, "it overran under `clock.overrun_policy: stop`; its line says when and by how much"
    LATE_START = 6, "it was late for its first real-time cycle (a start-up failure); its line says so"


class WrapperExit(DocumentedStatus):
    """What scripts/vcan_exec.sh, scripts/netns_exec.sh and scripts/vcan_tests.sh return of their own;
    otherwise the status of the command they ran (vcan_tests.sh: pytest's, of the first failing share;
    5 when no share ran a test, as pytest)."""

    USAGE = 2, "no command given, or a setting (`ABS_HIL_*`) that is not a number"
    TIMED_OUT = 124, "the UML guest outlasted `ABS_HIL_UML_TIMEOUT_S` and was killed (vcan_exec.sh)"
    NOT_RUN = 125, ("the command did not run or gave no status: no vcan0 and no UML guest, no network "
                    "namespace, a guest that crashed (as git bisect's 125: not the command's own)")
    SIGHUP = 129, "hung up: the guest is killed (vcan_exec.sh)"
    SIGINT = 130, "interrupted by SIGINT (vcan_tests.sh: or SIGTERM): the guests are killed"
    SIGTERM = 143, "ended by SIGTERM: the guest is killed (vcan_exec.sh)"
