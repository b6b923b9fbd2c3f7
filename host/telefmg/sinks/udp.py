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

    def send(self, q, *, seq: int = -1, state: str = "live", angles_deg=None) -> float:
        msg = {"type": "telefmg.hand_command", "version": 1, "hand": self.hand.name, "t": time.time(), "seq": seq,
               "state": state, "joints": dict(zip(self.hand.joint_names, (round(float(x), 5) for x in q)))}
        if angles_deg is not None:
            msg["human_deg"] = [round(float(x), 2) for x in angles_deg]
        try:
            self.sock.sendto(json.dumps(msg, separators=(",", ":")).encode(), self.addr)
        except BlockingIOError:
            pass
        self.sent += 1
        return time.perf_counter()

    def close(self) -> None:
        self.sock.close()
