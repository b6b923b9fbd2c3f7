"""The robot hand the page draws, as the view describes it: each STL file, placed in its body by the
frame the description gives, lies where MuJoCo puts that mesh; nothing MuJoCo leaves undrawn is drawn."""

import numpy as np
import pytest
from telefmg_view.hand_scene import HandScene

from teleop.retarget import load_hand


def stl_vertices(path) -> np.ndarray:
    data = path.read_bytes()
    n = int(np.frombuffer(data, np.uint32, 1, 80)[0])
    record = np.dtype([("normal", "<f4", 3), ("v", "<f4", (3, 3)), ("attr", "<u2")])
    return np.frombuffer(data[84 : 84 + 50 * n], record)["v"].reshape(-1, 3).astype(float)


def rotation(quat) -> np.ndarray:
    w, x, y, z = quat
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def test_each_stl_file_lies_in_its_body_where_mujoco_puts_the_mesh():
    scene = HandScene(load_hand("allegro"))
    m, mj = scene.model, scene.mj
    meshes = [g for g in scene.scene["geoms"] if g["type"] == "mesh"]
    assert len(meshes) == 21  # every visual mesh of the published hand
    body_geoms = [
        g
        for g in range(m.ngeom)
        if m.geom_type[g] == mj.mjtGeom.mjGEOM_MESH and m.geom_contype[g] == 0 and m.geom_conaffinity[g] == 0
    ]
    for described, g in zip(meshes, body_geoms):
        k = m.geom_dataid[g]
        assert described["mesh"] == scene.meshes[described["mesh"]].name
        v = stl_vertices(scene.meshes[described["mesh"]]) * described["scale"]
        placed = v @ rotation(np.array(described["quat"])).T + described["pos"]  # what the page does
        stored = m.mesh_vert[m.mesh_vertadr[k] : m.mesh_vertadr[k] + m.mesh_vertnum[k]]
        mujoco = stored @ rotation(m.geom_quat[g]).T + m.geom_pos[g]  # MuJoCo's mesh in the same body
        # MuJoCo keeps each distinct vertex once: compare the extents and a nearest-vertex distance
        assert np.allclose(placed.min(0), mujoco.min(0), atol=1e-5) and np.allclose(
            placed.max(0), mujoco.max(0), atol=1e-5
        )
        sample = placed[:: max(1, len(placed) // 200)]
        nearest = np.sqrt(((sample[:, None, :] - mujoco[None, :, :]) ** 2).sum(-1)).min(1)
        assert nearest.max() < 1e-5  # metres (the description rounds to 1e-6)


@pytest.mark.parametrize("hand", ["allegro", "five"])
def test_only_what_mujoco_draws_is_described(hand):
    scene = HandScene(load_hand(hand)).scene
    assert all(g["rgba"][3] > 0 for g in scene["geoms"])
    assert {g["type"] for g in scene["geoms"]} <= {"mesh", "box", "capsule", "sphere", "cylinder", "ellipsoid"}
    assert len(scene["joints"]) == len({j["name"] for b in scene["bodies"] for j in b["joints"] if j["index"] >= 0})
