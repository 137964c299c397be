"""The three node loops as threads in one process on python-can's virtual bus, with a recorder:
the rig without processes or a kernel bus, for unit tests and the bench (lock-step only: a
virtual bus has no kernel timestamps and the threads share one interpreter)."""

from __future__ import annotations

import threading
import time
from pathlib import Path

import can

from abs_hil.bus.codec import Codec
from abs_hil.config.scenario import Scenario
from abs_hil.node.link import build_parser
from abs_hil.rig.buslogs import BusLogs


def land_on_virtual_bus(scn: Scenario, codec: Codec, log_path: Path) -> tuple[dict[str, dict], float]:
    """Land `scn` (its can.interface must be `virtual`) recording the bus into `log_path` (the
    candump log) and, for each other format of can.log_formats, beside it (bus.mf4, ...), as `abs-hil run`.

    Returns each node's statistics (a node that raised: its `exit_reason` names the exception)
    and the wall time of the plant's loop.
    """
    import actuator_node.__main__ as actuator_main
    import controller_node.__main__ as controller_main
    import plant_node.__main__ as plant_main

    recorder = can.Bus(interface="virtual", channel=scn.can.channel)
    logs = BusLogs(log_path, scn.can.log_formats, codec.path)
    notifier = can.Notifier(recorder, list(logs.live))
    args = build_parser("plant").parse_args([])
    results: dict[str, dict] = {}

    def node(name, module):
        try:
            results[name] = module.run(scn, codec, args)
        except Exception as exc:    # reported, not raised: the caller judges what happened
            results[name] = {"exit_reason": f"{type(exc).__name__}: {exc}"}

    t0 = time.perf_counter()
    threads = [threading.Thread(target=node, args=(n, m), daemon=True)
               for n, m in (("actuator", actuator_main), ("controller", controller_main))]
    for t in threads:
        t.start()
    node("plant", plant_main)
    wall = time.perf_counter() - t0
    for t in threads:
        t.join(10)
    notifier.stop()
    logs.stop_live()
    recorder.shutdown()
    logs.write_deferred()
    return results, wall
