"""What a process has open on the network, from /proc (Linux): its UDP
sockets, the host's multicast memberships and the route of the LCM group.
Recorded by both processes while they run (driver_metrics.json, metrics.json)
and listed in docs/hardware.md."""
from __future__ import annotations

import os
import socket
import struct
import subprocess
from pathlib import Path


def _address(hex_address: str) -> str:
    """'0100007F:1DF3' (/proc/net/udp, little-endian IPv4) -> '127.0.0.1:7667'."""
    ip, port = hex_address.split(":")
    return f"{socket.inet_ntoa(struct.pack('<I', int(ip, 16)))}:{int(port, 16)}"


def _own_inodes() -> set:
    inodes = set()
    for fd in Path("/proc/self/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    return inodes


def udp_sockets() -> list[dict]:
    """This process's UDP (IPv4) sockets: {"local", "remote"} addresses."""
    path = Path("/proc/net/udp")
    if not path.exists():
        return []
    mine, out = _own_inodes(), []
    for line in path.read_text().splitlines()[1:]:
        f = line.split()
        if len(f) > 9 and f[9] in mine:
            out.append({"local": _address(f[1]), "remote": _address(f[2])})
    return sorted(out, key=lambda s: s["local"])


def multicast_memberships(group: str) -> list[str]:
    """The interfaces on which the host has joined ``group`` (/proc/net/igmp)."""
    path = Path("/proc/net/igmp")
    if not path.exists():
        return []
    want = f"{struct.unpack('<I', socket.inet_aton(group))[0]:08X}"
    devices, device = [], None
    for line in path.read_text().splitlines()[1:]:
        if not line.startswith("\t"):
            device = line.split()[1]
        elif line.split()[0] == want:
            devices.append(device)
    return devices


def route_of(group: str) -> str:
    """``ip route get GROUP``'s first line (the interface multicast to it takes)."""
    try:
        text = subprocess.run(["ip", "route", "get", group], capture_output=True,
                              text=True, timeout=5).stdout
    except (OSError, subprocess.SubprocessError):
        return ""
    first = text.strip().splitlines()[0] if text.strip() else ""
    return " ".join(w for w in first.split() if w != "rt_offload_failed")


def network_record(url: str) -> dict:
    """The sockets of this process, and the group's memberships and route."""
    group = url.split("//", 1)[-1].split(":", 1)[0] if url.startswith("udpm") else ""
    return {"url": url, "udp_sockets": udp_sockets(),
            "group_joined_on": multicast_memberships(group) if group else [],
            "group_route": route_of(group) if group else ""}
