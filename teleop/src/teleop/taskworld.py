"""MuJoCo worlds for the paper's grasp tasks (Table III): the hand palm-down on a vertical lift, one
object per grasp, all in simple geometry made here (nothing downloaded).

An attempt (GraspWorld.attempt): the object waits where the nominal grasp closes (held in place
as if resting on a table); the hand starts APPROACH_M above it, descends while the user pre-shapes
(opens) the hand, and follows the commanded joints throughout; at `release_s` the object is let go
and the lift raises the hand LIFT_M over LIFT_S; the grasp succeeds if the object then stays with the
palm (within HOLD_TOL_M) for HOLD_S: it is held against gravity for 2 s.
"""

from __future__ import annotations

import numpy as np

from telefmg.errors import ErrorCode, TeleFMGError

from .grasp_objects import (
    _KIND,
    _PALM_DOWN,
    _PALM_HEIGHT,
    GRASP_OBJECTS,
    OBJECT_FRICTION,
    GraspObject,
    fit_resting_pose,
)
from .hand_model import contact_body_names, hand_spec
from .mujoco_loader import load_mujoco, renderer
from .retarget import HandConfig, retarget

__all__ = [
    "GraspObject",
    "GRASP_OBJECTS",
    "GraspWorld",
    "task_worlds",
    "APPROACH_M",
    "LIFT_M",
    "LIFT_S",
    "HOLD_S",
    "HOLD_TOL_M",
]

APPROACH_M, LIFT_M, LIFT_S, HOLD_S, HOLD_TOL_M = 0.08, 0.10, 0.5, 2.0, 0.03


class GraspWorld:
    """One hand and one object (or none: gestures), stepped at the model's 2 ms."""

    def __init__(self, hand: HandConfig, task: str | None, nominal_q: np.ndarray | None = None) -> None:
        mj = self.mj = load_mujoco()
        self.hand, self.task = hand, task
        spec = hand_spec(hand, mj)
        spec.option.cone = mj.mjtCone.mjCONE_ELLIPTIC
        spec.option.impratio = 10.0
        spec.option.noslip_iterations = 5
        palm = spec.body("palm")
        palm.pos, palm.quat = [0, 0, _PALM_HEIGHT], _PALM_DOWN
        lift = palm.add_joint(name="lift", type=mj.mjtJoint.mjJNT_SLIDE, axis=[-1, 0, 0], range=[-0.05, 0.3])
        for b in spec.bodies:
            b.gravcomp = 1.0  # the arm carries the hand; only the object feels gravity
        act = spec.add_actuator(name="lift_act", target="lift", trntype=mj.mjtTrn.mjTRN_JOINT)
        act.set_to_position(kp=3000.0, kv=150.0)
        lift.damping = [5.0, 0.0, 0.0]
        cam = spec.worldbody.add_camera(name="task", pos=[0.15, -0.46, 0.37])
        cam.mode, cam.targetbody = mj.mjtCamLight.mjCAMLIGHT_TARGETBODY, "palm"
        spec.add_texture(
            name="sky",
            type=mj.mjtTexture.mjTEXTURE_SKYBOX,
            builtin=mj.mjtBuiltin.mjBUILTIN_GRADIENT,
            rgb1=[0.55, 0.62, 0.72],
            rgb2=[0.15, 0.17, 0.2],
            width=64,
            height=64,
        )
        spec.worldbody.add_light(pos=[0.1, -0.4, 0.7], dir=[0, 0.5, -1], diffuse=[0.7, 0.7, 0.7])
        if task is not None:
            obj = GRASP_OBJECTS[task]
            named = [b for role in obj.contact_roles for b in contact_body_names(hand, role)]
            missing = [b for b in named if spec.body(b) is None]
            if missing:
                raise TeleFMGError(
                    ErrorCode.BAD_FILE, f"{hand.path} names bodies {', '.join(missing)} that {hand.mjcf} does not have"
                )
            body = spec.worldbody.add_body(name="object", pos=[0.12, 0, 0.2])
            body.add_freejoint()
            for kind, size, pos, quat, mass in obj.geoms:
                body.add_geom(
                    type=getattr(mj.mjtGeom, _KIND[kind]),
                    size=list(size),
                    pos=list(pos),
                    quat=list(quat),
                    mass=mass,
                    rgba=[0.95, 0.55, 0.1, 1],
                    friction=[OBJECT_FRICTION, 0.02, 0.002],
                    condim=6,
                    contype=1,
                    conaffinity=3,
                )  # the hand (contype 2) touches it, not itself
            body.gravcomp = 0.0
        self._bind(spec.compile())
        self.object_home = None
        if task is not None:
            if nominal_q is None:
                raise TeleFMGError(ErrorCode.BAD_ARGUMENT, f"the {task} world needs the nominal grasp pose")
            self.object_home, self.object_quat = fit_resting_pose(self, GRASP_OBJECTS[task], nominal_q)
        self._resting = False

    def _bind(self, model) -> None:
        self.model = model
        self.data = self.mj.MjData(model)
        acts = {model.actuator(i).name: i for i in range(model.nu)}
        self._act = np.array([acts[f"{j}_act"] for j in self.hand.joint_names])
        self._lift_act = acts["lift_act"]
        self._qadr = np.array([model.joint(j).qposadr[0] for j in self.hand.joint_names])
        self._palm = model.body("palm").id
        if self.task is not None:
            self._obj_qadr = model.joint(model.body("object").jntadr[0]).qposadr[0]

    def reset(self, q: np.ndarray) -> None:
        m, d = self.model, self.data
        self.mj.mj_resetData(m, d)
        d.qpos[self._qadr] = q
        d.ctrl[self._act] = q
        if self.object_home is not None:
            self._place_object()
            self._resting = True
        self.mj.mj_forward(m, d)

    def _place_object(self) -> None:
        """Back to its resting place, still: until the release the object does not move (a table
        holding it would have to be shaped around every finger)."""
        q, d = self._obj_qadr, self.data
        d.qpos[q : q + 3] = self.object_home
        d.qpos[q + 3 : q + 7] = self.object_quat
        v = self.model.jnt_dofadr[self.model.body("object").jntadr[0]]
        d.qvel[v : v + 6] = 0.0

    def step(self, q_cmd: np.ndarray, lift_m: float, seconds: float) -> None:
        d = self.data
        d.ctrl[self._act] = q_cmd
        d.ctrl[self._lift_act] = lift_m
        for _ in range(max(1, int(round(seconds / self.model.opt.timestep)))):
            self.mj.mj_step(self.model, d)
            if self._resting:
                self._place_object()

    def attempt(
        self,
        t: np.ndarray,
        q_cmd: np.ndarray,
        descend: tuple[float, float],
        release_s: float,
        record: list | None = None,
        forces: list | None = None,
    ) -> dict:
        """Commands q_cmd[k] (rad) from time t[k] (s) until release_s + LIFT_S + HOLD_S; the hand goes
        down from APPROACH_M to the object over `descend` (start, end). Returns success and the
        object's largest drift from its place in the hand after the release (m). forces, if given,
        collects each command's actuator torques (N m, the hand's joint order)."""
        end = release_s + LIFT_S + HOLD_S
        keep = t <= end
        t, q_cmd = t[keep], q_cmd[keep]
        self.reset(q_cmd[0])
        ref, drift = None, 0.0
        for k in range(len(t)):
            now = t[k]
            dt = (t[k + 1] - now) if k + 1 < len(t) else 0.0
            if now < release_s:
                s = np.clip((now - descend[0]) / max(descend[1] - descend[0], 1e-6), 0.0, 1.0)
                lift = APPROACH_M * (1.0 - s)
            else:
                if ref is None:
                    self.release()
                    ref = self.object_in_palm_frame()
                lift = LIFT_M * min((now - release_s) / LIFT_S, 1.0)
            if k == 0:
                self.data.qpos[self.model.joint("lift").qposadr[0]] = lift
            self.step(q_cmd[k], lift, dt)
            if record is not None and k % 8 == 0:
                record.append(self.qpos())
            if forces is not None:
                forces.append(self.data.actuator_force[self._act].copy())
            if ref is not None:
                drift = max(drift, float(np.linalg.norm(self.object_in_palm_frame() - ref)))
        held = ref is not None and t[-1] >= end - 0.05 and drift < HOLD_TOL_M
        return {"held": bool(held), "drift_m": drift}

    def track(self, t: np.ndarray, q_cmd: np.ndarray, record: list | None = None) -> np.ndarray:
        """Follow the commands (no lift, no object); the joint angles after each, (T, n) rad."""
        self.reset(q_cmd[0])
        out = np.empty((len(t), len(self._qadr)))
        for k in range(len(t)):
            dt = (t[k + 1] - t[k]) if k + 1 < len(t) else 0.0
            self.step(q_cmd[k], 0.0, dt)
            out[k] = self.joints()
            if record is not None and k % 8 == 0:
                record.append(self.qpos())
        return out

    def release(self) -> None:
        self._resting = False

    def joints(self) -> np.ndarray:
        return self.data.qpos[self._qadr].copy()

    def object_in_palm_frame(self) -> np.ndarray:
        d = self.data
        rel = d.qpos[self._obj_qadr : self._obj_qadr + 3] - d.xpos[self._palm]
        return d.xmat[self._palm].reshape(3, 3).T @ rel

    def qpos(self) -> np.ndarray:
        return self.data.qpos.copy()

    def render(self, qpos_list, width: int = 240, height: int = 200) -> list[np.ndarray]:
        r = renderer(self.mj, self.model, height, width)
        out = []
        for q in qpos_list:
            self.data.qpos[:] = q
            self.mj.mj_forward(self.model, self.data)
            r.update_scene(self.data, camera="task")
            out.append(r.render().copy())
        r.close()
        return out


def task_worlds(hand: HandConfig) -> dict:
    """{None: the hand alone (gestures), grasp name: its world} for a hand whose JSON names its contact
    bodies (the Allegro); any other hand gets the hand alone and scores grasps by pose."""
    from telefmg.hand.poses import GRASPS

    worlds: dict[str | None, GraspWorld] = {None: GraspWorld(hand, None)}
    if "contact_bodies" in hand.raw:
        worlds.update({name: GraspWorld(hand, name, retarget(pose, hand)) for name, (pose, _) in GRASPS.items()})
    return worlds
