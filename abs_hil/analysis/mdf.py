"""ASAM MDF4 files of a run's bus log, through python-can and asammdf as their authors intend.

python-can's MF4Writer (`can.Logger` picks it from the `.mf4` suffix) writes the raw frames;
asammdf's bus-logging extraction decodes them with the DBC into one channel group per message,
its signals in physical values with the DBC's units, comments and value tables. Both need
asammdf, the optional extra `abs-hil[mdf]`.
"""

from __future__ import annotations

import json
import tempfile
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Mapping

import can

from abs_hil import lazy_asammdf
from abs_hil.bus.codec import DEFAULT_DBC_PATH
from abs_hil.config.scenario import MDF_INSTALL

SIGNALS_FILE = "bus_signals.mf4"
BUS_LOGS = ("bus.mf4", "bus.log")    # the export decodes the first of these the run folder has


class ExportError(Exception):
    """The export cannot be made; the message is one line naming the folder, the file or the extra."""


def need_asammdf(what: str) -> Any:
    """The asammdf module (taken back where the command line deferred it), or an ExportError saying
    what to install."""
    lazy_asammdf.restore()
    try:
        import asammdf
    except ImportError:
        raise ExportError(f"{what} needs asammdf, which is not installed: {MDF_INSTALL}") from None
    return asammdf


def fill_mf4(log_path: Path, writer: can.Listener) -> int:
    """Every frame of the candump log `log_path` into python-can's MF4 `writer`, then stopped (saved).

    The writer counts time from its own creation, so one opened before the frames were recorded
    keeps the recording's time axis; one opened later gives negative times (python-can #1629)."""
    frames = 0
    try:
        with can.LogReader(str(log_path)) as reader:
            for msg in reader:
                writer.on_message_received(msg)
                frames += 1
    finally:
        writer.stop()
    return frames


@dataclass(frozen=True)
class Export:
    path: Path
    source: Path                   # the bus log it was decoded from
    messages: tuple[str, ...]      # the DBC messages found on the bus, one channel group each
    signals: int


def find_bus_log(run_dir: Path) -> tuple[Path, Mapping[str, Any]]:
    """The run folder's bus log and its summary, or an ExportError naming what is missing."""
    summary_path = run_dir / "summary.json"
    if not run_dir.is_dir():
        raise ExportError(f"{run_dir}: no such folder")
    if not summary_path.is_file():
        raise ExportError(f"{run_dir}: not a run folder (no summary.json)")
    try:
        summary = json.loads(summary_path.read_text())
    except (OSError, ValueError) as exc:
        raise ExportError(f"{summary_path}: cannot be read ({exc})") from None
    if not isinstance(summary, dict) or not isinstance(summary.get("scenario", {}), dict):
        raise ExportError(f"{summary_path}: not the summary of a run")
    for name in BUS_LOGS:
        if (run_dir / name).is_file():
            return run_dir / name, summary
    raise ExportError(f"{run_dir}: no bus log ({' or '.join(BUS_LOGS)}); `abs-hil sim` lands without a bus, "
                      "`abs-hil run` records one")


def export_signals(run_dir: Path, out: Path | None = None) -> Export:
    """The DBC-decoded signals of the run's bus log as an MDF4 file (default RUN_DIR/bus_signals.mf4).

    One channel group per DBC message on the bus, named by asammdf ("CAN<bus> message ID=0x..."),
    its channels the message's signals (display names MESSAGE.SIGNAL) in physical values with their
    units and value tables. Time is bus time from the first frame (0 s); the header's start time
    is that frame's wall-clock time and its comment names the run and its stop."""
    run_dir = Path(run_dir)
    source, summary = find_bus_log(run_dir)
    asammdf = need_asammdf("abs-hil export --mf4")
    from asammdf.blocks.utils import MdfException

    # The DBC the run used, from its own record (summary.json holds its scenario).
    dbc = Path(summary.get("scenario", {}).get("can", {}).get("dbc_path") or DEFAULT_DBC_PATH)
    if not dbc.is_file():
        raise ExportError(f"{dbc}: the run's DBC (can.dbc_path) is not there")
    out = Path(out) if out is not None else run_dir / SIGNALS_FILE
    with tempfile.TemporaryDirectory(prefix="abs-hil-export-") as tmp:
        raw = source
        try:
            if source.suffix == ".log":
                raw = Path(tmp) / "bus.mf4"
                fill_mf4(source, can.Logger(str(raw)))
            with asammdf.MDF(raw) as mdf:
                decoded = mdf.extract_bus_logging(database_files={"CAN": [(dbc, 0)]},
                                                  ignore_value2text_conversion=False)
        except (OSError, ValueError, OverflowError, MdfException) as exc:   # OverflowError: a bus number > 255
            raise ExportError(f"{source}: cannot be read as a bus log ({exc})") from None
        try:
            if not decoded.groups:
                raise ExportError(f"{source}: no frame of {dbc.name} in it")
            # Bus time from the first frame; cut moves the header's start time by as much.
            signals = decoded.cut(start=0, whence=1, time_from_zero=True)
        finally:
            decoded.close()
        try:
            messages = tuple(_message_name(g.channel_group.comment) for g in signals.groups)
            count = sum(len(g.channels) - 1 for g in signals.groups)    # less each group's time channel
            signals.header.comment = _header_comment(run_dir, source, dbc, summary, asammdf.__version__)
            written = signals.save(out, overwrite=True, compression=2)    # transposed deflate
        except OSError as exc:
            raise ExportError(f"{out}: cannot be written ({exc})") from None
        finally:
            signals.close()
    return Export(Path(written), source, messages, count)


def _message_name(group_comment: str) -> str:
    # asammdf's group comment: "CAN0 - message PLANT_Speeds 0x100 EXT=False"
    words = group_comment.split()
    return words[words.index("message") + 1] if "message" in words else group_comment


def _header_comment(run_dir: Path, source: Path, dbc: Path, summary: Mapping[str, Any], version: str) -> str:
    stop = (f"stopped in {summary['stop_time_s']:.3f} s over {summary['stop_distance_m']:.2f} m"
            if summary.get("stopped") else f"not stopped ({summary.get('reason', 'incomplete')})")
    return (f"abs-hil run {run_dir.resolve().name}: scenario {summary.get('scenario', {}).get('name', '?')}, "
            f"controller {summary.get('controller', '?')}, actuator {summary.get('actuator', '?')}; {stop} "
            f"(summary.json). Signals of {source.name} decoded with {dbc.name} by asammdf {version}; time is bus "
            "time from the first frame, PLANT_SimTime.SIM_TIME the simulated time.")
