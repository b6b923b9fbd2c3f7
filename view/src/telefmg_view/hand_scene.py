"""The robot hand for the page's 3-D view, read from the same MuJoCo model the sinks and the task worlds
load (`teleop.hand_model.hand_spec`): its body tree with each body's rest frame and hinge, and its
visual geoms, meshes as the hand's own STL files (served as they are, drawn with three.js's STL loader).

MuJoCo stores a mesh centred and turned to its principal axes (`mesh_pos`, `mesh_quat`), and a geom's
frame is that of the stored mesh; the page loads the unmodified STL, so each mesh carries the frame of
the file in its body: rotation geom_quat * conj(mesh_quat), at geom_pos - R(that) * mesh_pos."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from teleop.hand_model import hand_spec
from teleop.mujoco_loader import load_mujoco
from teleop.retarget import HandConfig

__all__ = ["HandScene"]

_PRIMITIVES = {"box", "capsule", "sphere", "cylinder", "ellipsoid"}


def _r(values) -> list[float]:
    return [round(float(v), 6) for v in values]


class HandScene:
    """`scene`: the JSON the page builds the hand from; `meshes`: file name -> path, the only files served."""

    def __init__(self, hand: HandConfig) -> None:
        mj = load_mujoco()
        self.mj, self.hand = mj, hand
        spec = hand_spec(hand, mj)
        mesh_dir = (hand.mjcf.parent / (spec.meshdir or "")).resolve()
        mesh_files = {m.name: Path(m.file).name for m in spec.meshes}
        self.model = spec.compile()
        self.meshes: dict[str, Path] = {f: mesh_dir / f for f in mesh_files.values()}
        m = self.model
        self._qadr = np.array([m.joint(j).qposadr[0] for j in hand.joint_names])
        self.scene = {
            "hand": hand.name,
            "joints": list(hand.joint_names),
            "bodies": [self._body(b) for b in range(1, m.nbody)],
            "geoms": [g for g in (self._geom(i, mesh_files) for i in self._visual_geoms()) if g is not None],
            "open_pose": _r(hand.open_pose()),
        }

    def _body(self, b: int) -> dict:
        m, joints = self.model, []
        for j in range(m.body_jntadr[b], m.body_jntadr[b] + m.body_jntnum[b]):
            if m.jnt_type[j] != self.mj.mjtJoint.mjJNT_HINGE:
                continue  # the hands have hinges only; a slide or ball joint stays at rest here
            name = m.joint(j).name
            index = self.hand.joint_names.index(name) if name in self.hand.joint_names else -1
            joints.append({"name": name, "index": index, "axis": _r(m.jnt_axis[j]), "pos": _r(m.jnt_pos[j])})
        return {
            "name": m.body(b).name,
            "parent": int(m.body_parentid[b]) - 1,  # -1: the world
            "pos": _r(m.body_pos[b]),
            "quat": _r(m.body_quat[b]),  # w, x, y, z as MuJoCo
            "joints": joints,
        }

    def _visual_geoms(self) -> list[int]:
        """The geoms that do not collide (the published hand's visual class); all, when a hand has none."""
        m = self.model
        solid = [g for g in range(m.ngeom) if m.geom_bodyid[g] > 0]
        visual = [g for g in solid if m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0]
        return visual or solid

    def _geom(self, g: int, mesh_files: dict[str, str]) -> dict | None:
        m, mj = self.model, self.mj
        kind = mj.mjtGeom(m.geom_type[g]).name.removeprefix("mjGEOM_").lower()
        mat = m.geom_matid[g]
        rgba = m.mat_rgba[mat] if mat >= 0 else m.geom_rgba[g]
        if rgba[3] == 0:
            return None  # MuJoCo does not draw it either
        out = {"body": int(m.geom_bodyid[g]) - 1, "type": kind, "rgba": _r(rgba)}
        if kind == "mesh":
            k = m.geom_dataid[g]
            conj = np.array(m.mesh_quat[k]) * [1, -1, -1, -1]
            quat, rot = np.zeros(4), np.zeros(9)
            mj.mju_mulQuat(quat, m.geom_quat[g], conj)
            mj.mju_quat2Mat(rot, quat)
            pos = m.geom_pos[g] - rot.reshape(3, 3) @ m.mesh_pos[k]
            out.update(mesh=mesh_files[m.mesh(k).name], pos=_r(pos), quat=_r(quat), scale=_r(m.mesh_scale[k]))
            return out
        if kind not in _PRIMITIVES:
            return None
        out.update(pos=_r(m.geom_pos[g]), quat=_r(m.geom_quat[g]), size=_r(m.geom_size[g]))
        return out

    def body_positions(self, q: np.ndarray) -> dict[str, list[float]]:
        """Each body's origin in the hand's frame at joint positions q (hand.joint_names order): MuJoCo's
        own forward kinematics, what the page's scene graph must agree with."""
        d = self.mj.MjData(self.model)
        d.qpos[self._qadr] = q
        self.mj.mj_kinematics(self.model, d)
        return {self.model.body(b).name: d.xpos[b].tolist() for b in range(1, self.model.nbody)}
