"""UDP JSON sink: one datagram per command (schema in docs/TELEOP.md)."""

from __future__ import annotations

import json
import socket
import time

__all__ = ["UdpSink"]


class UdpSink:
    def __init__(self, host: str, port: int, hand) -> None:
        self.addr = (host, port)
        self.hand = hand
        self.sock = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
        self.sock.setblocking(False)
        self.sent = 0
        # the message is formatted from one template (a hot path: json.dumps of a dict costs 3x more)
        head = json.dumps({"type": "telefmg.hand_command", "version": 1, "hand": hand.name}, separators=(",", ":"))
        joints = ",".join(f"{json.dumps(n)}:%.9f" for n in hand.joint_names)  # 1e-9 rad: as the ROS sinks send
        self._fmt = head[:-1] + ',"t":%.6f,"seq":%d,"state":"%s","joints":{' + joints + "}"

    def send(self, q, *, seq: int = -1, state: str = "live", angles_deg=None, stamp: float | None = None) -> float:
        text = self._fmt % (time.time() if stamp is None else stamp, seq, state, *q)
        if angles_deg is not None:
            text += ',"human_deg":[' + ",".join(f"{x:.2f}" for x in angles_deg) + "]"
        try:
            self.sock.sendto((text + "}").encode(), self.addr)
        except BlockingIOError:
            pass
        self.sent += 1
        return time.perf_counter()

    def close(self) -> None:
        self.sock.close()
