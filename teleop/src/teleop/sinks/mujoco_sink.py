"""MuJoCo hand simulation as a sink: position actuators follow the commands; the joint state is
recorded so pictures are rendered offscreen afterwards (MUJOCO_GL=osmesa or egl), off the hot path."""

from __future__ import annotations

import time

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from ..mujoco_loader import load_mujoco, renderer

__all__ = ["MujocoSink"]


class MujocoSink:
    def __init__(self, hand, model_path: str | None = None, record_hz: float = 6.0) -> None:
        mj = load_mujoco()
        self.mj, self.hand = mj, hand
        path = str(model_path or hand.mjcf)
        if model_path is None:
            from ..hand_model import hand_spec

            self.model = hand_spec(hand, mj).compile()
        else:
            try:
                self.model = mj.MjModel.from_xml_path(path)
            except Exception as e:
                raise TeleFMGError(ErrorCode.BAD_FILE, f"cannot load hand model {path}: {e}") from None
        self.data = mj.MjData(self.model)
        acts = {self.model.actuator(i).name: i for i in range(self.model.nu)}
        try:
            self._act = np.array([acts[f"{j}_act"] if f"{j}_act" in acts else acts[j] for j in hand.joint_names])
        except KeyError as e:
            raise TeleFMGError(ErrorCode.BAD_FILE, f"{path} has no actuator for joint {e}") from None
        self._qadr = np.array([self.model.joint(j).qposadr[0] for j in hand.joint_names])
        q0 = hand.open_pose()
        self.data.qpos[self._qadr] = q0
        self.data.ctrl[self._act] = q0
        self._t_last: float | None = None
        self._record_dt, self._t_rec = 1.0 / record_hz, -1e9
        self.frames_q: list[np.ndarray] = []
        self.frames_t: list[float] = []
        self.sent = 0

    def send(self, q, **_) -> float:
        now = time.monotonic()
        self.data.ctrl[self._act] = q
        dt = 0.0 if self._t_last is None else min(now - self._t_last, 0.1)
        self._t_last = now
        for _step in range(int(round(dt / self.model.opt.timestep))):
            self.mj.mj_step(self.model, self.data)
        if now - self._t_rec >= self._record_dt:
            self._t_rec = now
            self.frames_q.append(self.data.qpos.copy())
            self.frames_t.append(now)
        self.sent += 1
        return time.perf_counter()

    def reached(self) -> np.ndarray:
        """The simulated hand's joint positions now (rad, the hand's joint order): what it reached."""
        return self.data.qpos[self._qadr].copy()

    def render(self, qpos_list, width: int = 320, height: int = 240) -> list[np.ndarray]:
        r = renderer(self.mj, self.model, height, width)
        d = self.mj.MjData(self.model)
        out = []
        try:
            for q in qpos_list:
                d.qpos[:] = q
                self.mj.mj_forward(self.model, d)
                r.update_scene(d, "front")
                out.append(r.render().copy())
        finally:
            r.close()
        return out

    def write_gif(self, path: str, fps: float | None = None, width: int = 240, height: int = 180) -> str:
        from PIL import Image

        fps = fps or 1.0 / self._record_dt
        images = [Image.fromarray(im) for im in self.render(self.frames_q, width, height)]
        if not images:
            raise TeleFMGError(ErrorCode.BAD_ARGUMENT, "nothing was simulated, so there is no GIF to write")
        images[0].save(path, save_all=True, append_images=images[1:], duration=int(1000 / fps), loop=0)
        return path

    def close(self) -> None:
        pass
