"""The check several tests make of a landing over a bus: the three node loops in lock step on
python-can's virtual bus land exactly as `sim` with the DBC encoding (abs_hil/rig/sim.py)."""

from abs_hil.bus.codec import Codec
from abs_hil.rig import virtual as virtual_rig
from abs_hil.rig.orchestrator import check_only
from abs_hil.rig.sim import run_landing


def lockstep_equals_sim(scn, tmp_path, **in_process):
    """Land `scn` (can.interface virtual, clock.mode lockstep) over the bus and in process with the DBC
    encoding (and `in_process`, run_landing's way of the same faults); assert that the plant's stop time
    and distance are the same to the last bit. Returns (each node's statistics, the in-process landing,
    the codec)."""
    check_only(scn, ("plant", "controller", "actuator"))       # the bus carries it
    codec = Codec.load()
    results, _ = virtual_rig.land_on_virtual_bus(scn, codec, tmp_path / "bus.log")
    landing = run_landing(scn, codec=codec, **in_process)
    assert results["plant"]["exit_reason"] == "stopped" and landing.stopped, results["plant"].get("exit_reason")
    assert results["plant"]["sim_time_s"] == landing.trace["time_s"][-1]
    assert results["plant"]["stop_distance_m"] == landing.trace["distance_m"][-1]
    return results, landing, codec
