"""Each package installs from a real wheel on its own (no source tree, no editable paths): the wheels
carry their data (ONNX models, the emulator's native core, hand models, the shipped checkpoint) and
the entry points that plug sim:// and the subcommands into the driver."""

import json
import os
import subprocess
import sys
import venv
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = ("host", "hil_sim", "model_export", "teleop", "view")
pytestmark = [pytest.mark.slow, pytest.mark.emulator, pytest.mark.timeout(900)]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    if not (REPO / "hil_sim/src/hil_sim/_native/libtelefmg_sim.so").exists():
        pytest.fail("the emulator core is not built: run `make native` first")
    tmp = tmp_path_factory.mktemp("wheels")
    wheels = tmp / "wheels"
    subprocess.run(
        [
            sys.executable,
            "-m",
            "pip",
            "wheel",
            "-q",
            "--no-deps",
            "--no-build-isolation",
            "-w",
            str(wheels),
            *[str(REPO / p) for p in PACKAGES],
        ],
        check=True,
        capture_output=True,
        cwd=tmp,
    )
    built = sorted(p.name for p in wheels.glob("*.whl"))
    assert len(built) == 5, built
    env_dir = tmp / "venv"
    venv.create(env_dir, with_pip=True)
    py = env_dir / "bin" / "python"
    # torch comes from the same pinned CPU build the project uses everywhere; --no-compile: the
    # byte-compiling of every dependency's files (half the install) is not what is tested here
    subprocess.run(
        [str(py), "-m", "pip", "install", "-q", "--no-compile", "torch==2.13.0", *map(str, wheels.glob("*.whl"))],
        check=True,
        capture_output=True,
        cwd=tmp,
    )
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    return env_dir, tmp, env


def run(installed, *args, timeout=120):
    env_dir, cwd, env = installed
    return subprocess.run(
        [str(env_dir / "bin" / "telefmg"), *args], capture_output=True, text=True, cwd=cwd, env=env, timeout=timeout
    )


def test_info_and_stream_from_the_wheels(installed):
    r = run(installed, "info", "--port", "sim://", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["device_kind"] == "band"
    r = run(installed, "stream", "--port", "sim://", "--count", "50", "--format", "jsonl")
    assert r.returncode == 0, r.stderr
    assert len(r.stdout.splitlines()) == 50


def test_the_installed_code_is_the_wheels_not_the_checkout(installed):
    env_dir, cwd, env = installed
    code = (
        "import telefmg, hil_sim, model_export, teleop, json; "
        "print(json.dumps([m.__file__ for m in (telefmg, hil_sim, model_export, teleop)]))"
    )
    r = subprocess.run([str(env_dir / "bin" / "python"), "-c", code], capture_output=True, text=True, cwd=cwd, env=env)
    assert r.returncode == 0, r.stderr
    for path in json.loads(r.stdout):
        assert str(env_dir) in path and str(REPO) not in path


def test_package_data_and_plugins_come_with_the_wheels(installed):
    r = run(installed, "--help")
    for command in ("sim", "train", "teleop", "demo", "table3", "infer", "view"):
        assert f"    {command} " in r.stdout, command
    r = run(installed, "infer", "--port", "sim://?seed=2", "--count", "5", "--format", "jsonl")  # shipped ONNX
    assert r.returncode == 0 and len(r.stdout.splitlines()) == 5, r.stderr
    env_dir, cwd, env = installed
    code = (
        "from teleop.retarget import load_hand; from model_export.registry import shipped_checkpoint; "
        "from teleop.hand_model import hand_spec; "
        "h = load_hand('allegro'); assert shipped_checkpoint().stat().st_size > 100000; "
        "print(h.name, hand_spec(h).compile().nmesh)"  # the real Allegro's meshes came with the wheel
    )
    r = subprocess.run([str(env_dir / "bin" / "python"), "-c", code], capture_output=True, text=True, cwd=cwd, env=env)
    assert r.returncode == 0 and r.stdout.strip() == "allegro 11", r.stderr


def test_the_views_page_and_its_three_js_come_with_the_wheel(installed):
    env_dir, cwd, env = installed
    code = (
        "from importlib import resources; s = resources.files('telefmg_view') / 'static'; "
        "names = ['index.html', 'app.js', 'plots.js', 'hand3d.js', 'vendor/three/build/three.module.js', "
        "'vendor/three/build/three.core.js', 'vendor/three/addons/loaders/STLLoader.js', "
        "'vendor/three/addons/controls/OrbitControls.js', 'vendor/three/addons/utils/BufferGeometryUtils.js', "
        "'vendor/three/LICENSE']; "
        "print(all((s / n).is_file() for n in names)); "
        "from teleop.retarget import load_hand; from telefmg_view.hand_scene import HandScene; "
        "print(sorted(HandScene(load_hand('allegro')).meshes.values())[0].is_file())"  # the meshes it serves
    )
    r = subprocess.run([str(env_dir / "bin" / "python"), "-c", code], capture_output=True, text=True, cwd=cwd, env=env)
    assert r.returncode == 0 and r.stdout.split() == ["True", "True"], r.stdout + r.stderr
