"""Opening the rig's CAN bus from the scenario, with one clear line when it is not there."""

from __future__ import annotations

import contextlib
import errno
import os
import socket
from collections.abc import Iterator
from typing import Any

import can

from abs_hil.bus.udp_filter import attach_id_filter
from abs_hil.config.scenario import CanParams


class BusError(Exception):
    """The configured bus cannot be opened; the message says which and what to do."""


HOW_TO = ("run scripts/up_vcan.sh (where the kernel lacks CAN, run the rig through "
          "scripts/vcan_exec.sh or `make hil`, which use a UML guest)")


# A SocketCAN device carries CAN FD frames at CANFD_MTU (72); at CAN_MTU (16) only classical ones
CANFD_MTU = 72


def open_bus(params: CanParams, can_filters: list[dict] | None = None, fd: bool = False, **kwargs) -> can.BusABC:
    """A `can.Bus` from the scenario's `can:` section; python-can's config and CAN_* variables
    fill in whatever the section leaves empty. `fd`: the run sends CAN FD frames (per-wheel channels,
    abs_hil/bus/wheel_frames.py), so the bus is opened for them, and a SocketCAN device that cannot
    carry them is refused here, in one line, rather than at the first frame."""
    config: dict[str, Any] = {}
    if fd:
        config["fd"] = True
        if params.interface == "socketcan":
            check_fd_mtu(params.channel)
        elif params.interface not in ("", "virtual", "udp_multicast"):
            config["data_bitrate"] = params.data_bitrate_bps
    if params.interface:
        config["interface"] = params.interface
    if params.channel:
        config["channel"] = params.channel
    if params.interface not in ("", "socketcan", "virtual"):
        config["bitrate"] = params.bitrate_bps      # an adapter sets its own; for SocketCAN, `ip link` does
    try:
        bus = can.Bus(can_filters=can_filters, **config, **kwargs)
    except OSError as exc:
        where = f"{params.interface}:{params.channel}"
        if exc.errno == errno.ENODEV:
            raise BusError(f"bus {where}: no such CAN interface; {HOW_TO}") from None
        if exc.errno == errno.EAFNOSUPPORT:
            raise BusError(f"bus {where}: this kernel has no CAN support; {HOW_TO}") from None
        raise BusError(f"bus {where}: cannot open ({exc.strerror or exc}); {HOW_TO}") from None
    except (can.CanError, ValueError, ImportError) as exc:
        raise BusError(f"bus {params.interface}:{params.channel}: cannot open ({exc})") from None
    exact = [f["can_id"] for f in can_filters or () if f.get("can_mask") == 0x7FF and not f.get("extended")]
    if params.interface == "udp_multicast" and can_filters and len(exact) == len(can_filters):
        # udp_multicast filters in Python, after it has received every frame on the bus; the
        # kernel drops those the node does not consume first, as SocketCAN's filters do
        with bus_socket(bus) as sock:
            if sock is not None:
                attach_id_filter(sock, exact)
    return bus


def send_timeout_s(params: CanParams) -> float | None:
    """The wait a node's send may take for room in the queue. python-can's udp_multicast turns a
    send's timeout into its socket's, and CPython then polls before every sendto and recvmsg on that
    socket: two of a node's five system calls per frame (strace). Without one its datagram send
    blocks only while the socket's buffer is full; socketcan selects before each send either way."""
    return None if params.interface == "udp_multicast" else 0.05


def check_fd_mtu(channel: str, sys_net: str = "/sys/class/net") -> None:
    """A SocketCAN device at the classical MTU cannot carry the per-wheel frames (its sends fail with EINVAL)."""
    try:
        with open(os.path.join(sys_net, channel, "mtu")) as f:
            mtu = int(f.read())
    except (OSError, ValueError):
        return          # no such device here: opening the bus says so
    if mtu < CANFD_MTU:
        raise BusError(f"bus socketcan:{channel}: MTU {mtu} carries classical CAN only, and per-wheel channels "
                       f"(controller.channels) send CAN FD frames; `ip link set {channel} mtu {CANFD_MTU}` "
                       "(scripts/up_vcan.sh sets it), or controller.channels single")


@contextlib.contextmanager
def bus_socket(bus: can.BusABC) -> Iterator[socket.socket | None]:
    """A second handle on the bus's own socket, through its file descriptor (python-can's
    `BusABC.fileno`), for the socket options python-can does not set; None for a bus without one
    (virtual). Closing the handle leaves the bus's socket open."""
    try:
        fd = bus.fileno()
    except NotImplementedError:
        fd = -1
    if fd < 0:
        yield None
        return
    sock = socket.socket(fileno=os.dup(fd))
    try:
        yield sock
    finally:
        sock.close()
