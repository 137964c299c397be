"""The run's bus logs: python-can's writers, one per format of can.log_formats, beside the candump log.

The candump .log, the .asc and the .blf are written as the frames arrive. The .mf4 (python-can's
MF4Writer, which needs asammdf) is opened with them, so that its time axis starts where theirs
does, but filled from the .log once the landing is over: it costs about 0.25 ms a frame, three
quarters of a core at the rig's three frames per 1 ms cycle in real time, in the recorder's
thread, whose lag loses frames; the calibration does not measure it either.
"""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Sequence

import can

from abs_hil.analysis.mdf import fill_mf4, need_asammdf

log = logging.getLogger(__name__)

class BusLogs:
    def __init__(self, log_path: Path, formats: Sequence[str], dbc_path: Path | None = None):
        """Writers for `log_path` (the candump log, always in `formats`) and `log_path` with each
        other format's suffix. The .mf4 embeds `dbc_path` (MF4Writer's own attachment)."""
        self.log_path = log_path
        self.live = [can.Logger(str(self.path(fmt))) for fmt in formats if fmt != "mf4"]
        if "mf4" in formats:
            need_asammdf("can.log_formats mf4")
        self.mf4 = (can.Logger(str(self.path("mf4")), database=str(dbc_path) if dbc_path else None)
                    if "mf4" in formats else None)

    def path(self, fmt: str) -> Path:
        return self.log_path.with_suffix(f".{fmt}")

    def stop_live(self) -> None:
        """Flush and close the writers fed during the landing: the logs are complete up to now."""
        for writer in self.live:
            writer.stop()

    def write_deferred(self) -> None:
        """The .mf4 from the complete candump log (after stop_live)."""
        if self.mf4 is not None:
            log.info("writing %s from %s (python-can's MF4Writer, about 0.25 ms a frame)", self.path("mf4").name,
                     self.log_path.name)
            fill_mf4(self.log_path, self.mf4)
            self.mf4 = None
