"""A hand's MuJoCo model, ready for the sink and the task worlds: `hand_spec(hand)`.

Project-made hands (`five.xml`) already follow the conventions and load as they are. A published
model (the real Allegro Hand v3, `allegro_v3/`) is loaded unchanged from its own files and adapted
here, as its JSON's `"adapt"` block says:
- its base is fixed (free joints removed) and everything on the palm moved up `palm_shift_z_m`, so the
  palm's heel is at z = 0 and the finger bases near 0.095 m (palm normal +x, fingers along +z: the
  worlds' hand frame);
- its actuators are renamed `<joint>_act`, their velocity gain set to `servo_kv` (the published kv
  makes a 1 rad step take 0.77 s; docs/TELEOP.md); its collision geoms touch objects but not each
  other (contype 2, conaffinity 1) with the stated friction and contact dimension;
- each actuator's torque limited as the real hand's driver limits its motor current
  (`torque_limit_nm`, per joint of a finger and of the thumb: a finger pressing an object stops
  pushing harder, as the paper's "maximum current limit"; the published model has no limit);
- joint armature (the reflected inertia of each joint's motor and gearbox, which the published model
  leaves out), the stated joint damping and the implicit-fast integrator;
- a floor, lights and the `front` camera for the pictures.
"""

from __future__ import annotations

from typing import Any

from telefmg.errors import ErrorCode, TeleFMGError

from .retarget import HandConfig

__all__ = ["hand_spec", "contact_body_names"]

_FLOOR_Z = -0.25


def hand_spec(hand: HandConfig, mj: Any = None):
    """The hand's MjSpec (compile it, or add to it first)."""
    if mj is None:
        from .mujoco_loader import load_mujoco

        mj = load_mujoco()
    try:
        spec = mj.MjSpec.from_file(str(hand.mjcf))
    except Exception as e:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"cannot load hand model {hand.mjcf}: {e}") from None
    adapt = hand.raw.get("adapt")
    if adapt is not None:
        _adapt(spec, hand, adapt, mj)
    return spec


def contact_body_names(hand: HandConfig, role: str) -> list[str]:
    """The hand's bodies that play a grasp role ("index_distal", "palm", ...)."""
    roles = hand.raw.get("contact_bodies", {})
    if role not in roles:
        raise TeleFMGError(
            ErrorCode.BAD_ARGUMENT,
            f"{hand.name} names no bodies for the grasp role {role!r}; the grasp worlds need "
            f"'contact_bodies' in {hand.path} (score this hand by pose instead)",
        )
    return list(roles[role])


def _adapt(spec, hand: HandConfig, adapt: dict, mj) -> None:
    spec.compiler.degree = False
    spec.option.timestep = 0.002
    spec.option.integrator = mj.mjtIntegrator.mjINT_IMPLICITFAST
    spec.visual.global_.offwidth, spec.visual.global_.offheight = 640, 480
    base = spec.body(adapt["base_body"])
    if base is None:
        raise TeleFMGError(ErrorCode.BAD_FILE, f"{hand.mjcf} has no body {adapt['base_body']!r} ({hand.path})")
    for j in list(base.joints):  # a free base would fall; the arm (or the lift) carries the hand
        spec.delete(j)
    base.name = "palm"
    base.pos, base.quat = [0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]
    shift = float(adapt["palm_shift_z_m"])
    for child in list(base.bodies) + list(base.geoms):
        child.pos = [child.pos[0], child.pos[1], child.pos[2] + shift]
    friction = list(adapt["friction"])
    for g in spec.geoms:
        if g.contype or g.conaffinity:  # collision geoms; visual meshes stay out of contacts
            g.contype, g.conaffinity, g.condim = 2, 1, int(adapt["condim"])
            g.friction = friction
    joints = set(hand.joint_names)
    for j in spec.joints:
        if j.name in joints:
            j.armature, j.damping = float(adapt["armature"]), [float(adapt["damping"]), 0.0, 0.0]
    kv = float(adapt["servo_kv"])
    limits = _torque_limits(hand, adapt.get("torque_limit_nm"))
    for a in spec.actuators:
        if a.target in joints:
            a.name = f"{a.target}_act"
            a.biasprm = [a.biasprm[0], a.biasprm[1], -kv] + list(a.biasprm[3:])
            if a.target in limits:
                a.forcelimited = mj.mjtLimited.mjLIMITED_TRUE
                a.forcerange = [-limits[a.target], limits[a.target]]
    _scene(spec, mj)


def _torque_limits(hand: HandConfig, table: dict | None) -> dict[str, float]:
    """joint name -> its actuator's torque limit (N m), from {"finger": [j0..j3], "thumb": [...]}."""
    if not table:
        return {}
    out: dict[str, float] = {}
    for finger, spec in hand.raw["fingers"].items():
        per_joint = table["thumb" if finger == "thumb" else "finger"]
        if len(per_joint) != len(spec["joints"]) or min(per_joint) <= 0:
            raise TeleFMGError(
                ErrorCode.BAD_FILE,
                f"{hand.path}: torque_limit_nm needs one positive limit per joint of each finger "
                f"({len(spec['joints'])}), got {per_joint}",
            )
        out.update(zip(spec["joints"], (float(v) for v in per_joint)))
    return out


def _scene(spec, mj) -> None:
    spec.add_texture(
        name="grid",
        type=mj.mjtTexture.mjTEXTURE_2D,
        builtin=mj.mjtBuiltin.mjBUILTIN_CHECKER,
        rgb1=[0.92, 0.92, 0.94],
        rgb2=[0.82, 0.84, 0.88],
        width=256,
        height=256,
    )
    mat = spec.add_material(name="floor")
    mat.textures[mj.mjtTextureRole.mjTEXROLE_RGB] = "grid"
    mat.texrepeat = [8, 8]
    world = spec.worldbody
    world.add_geom(
        name="floor",
        type=mj.mjtGeom.mjGEOM_PLANE,
        size=[1, 1, 0.01],
        pos=[0, 0, _FLOOR_Z],
        material="floor",
        contype=2,
        conaffinity=1,
    )
    world.add_light(pos=[0.4, 0.3, 0.8], dir=[-0.4, -0.3, -0.8], diffuse=[0.9, 0.9, 0.9])
    world.add_light(pos=[0.3, -0.3, 0.4], dir=[-0.3, 0.3, -0.3], diffuse=[0.5, 0.5, 0.5])
    cam = world.add_camera(name="front", pos=[0.36, -0.27, 0.26])
    cam.mode, cam.targetbody = mj.mjtCamLight.mjCAMLIGHT_TARGETBODY, "palm"
