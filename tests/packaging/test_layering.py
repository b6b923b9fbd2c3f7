"""The Python side's arrows run one way: protocol -> driver -> {emulator, models} -> teleop apps, and
inside the driver's package from its base rooms up to its command line.

Every module's imports are read from its source (top-level and the lazy ones inside functions) and
each is checked against what its layer, and inside telefmg its room, may use. A command module (a `cli`
package or module of any package) is a leaf: only other command modules import it."""

import ast
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
PACKAGES = {
    "telefmg": REPO / "host" / "src" / "telefmg",
    "hil_sim": REPO / "hil_sim" / "src" / "hil_sim",
    "model_export": REPO / "model_export" / "src" / "model_export",
    "teleop": REPO / "teleop" / "src" / "teleop",
    "telefmg_view": REPO / "view" / "src" / "telefmg_view",
    "research": REPO / "research",  # the studies: may use every package, and no package uses them
}
# The only teleop modules that run the emulator and the model tools: the demo and Table III (its
# new-user columns in a module of their own).
SIM_APPS = {"teleop.demo", "teleop.table3", "teleop.table3_new_users", "teleop.table3_seeds"}


def layer(module: str) -> str | None:
    if module == "telefmg.protocol" or module.startswith("telefmg.protocol."):
        return "protocol"
    top = module.split(".")[0]
    return {
        "telefmg": "driver",
        "hil_sim": "emulator",
        "model_export": "models",
        "teleop": "teleop",
        "telefmg_view": "view",
        "research": "research",
    }.get(top)


def allowed(importer: str) -> set[str]:
    own = layer(importer)
    base = {
        "protocol": {"protocol"},
        "driver": {"protocol", "driver"},
        "emulator": {"protocol", "driver", "emulator"},
        "models": {"protocol", "driver", "models"},
        "teleop": {"protocol", "driver", "teleop"},
        "view": {"protocol", "driver", "teleop", "view"},  # the 3-D hand: teleop's retargeting and model
        "research": {"protocol", "driver", "emulator", "models", "teleop", "view", "research"},
    }[own]
    if importer in SIM_APPS:
        base |= {"emulator", "models"}
    return base


def module_name(package: str, root: Path, path: Path) -> str:
    parts = [package, *path.relative_to(root).with_suffix("").parts]
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


def imports_of(path: Path, module: str) -> list[str]:
    tree = ast.parse(path.read_text(), str(path))
    is_pkg = path.name == "__init__.py"
    out = []
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out += [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against this module's package
                base = module.split(".")
                base = base if is_pkg else base[:-1]
                base = base[: len(base) - (node.level - 1)]
                target = ".".join(base + ([node.module] if node.module else []))
            else:
                target = node.module or ""
            out.append(target)
            # `from telefmg import protocol` names a lower layer than its package
            out += [f"{target}.{a.name}" for a in node.names if layer(f"{target}.{a.name}") != layer(target)]
    return out


def all_modules():
    for package, root in PACKAGES.items():
        for path in sorted(root.rglob("*.py")):
            yield module_name(package, root, path), path


def violations(modules) -> list[str]:
    bad = []
    for module, path in modules:
        for target in imports_of(path, module):
            target_layer = layer(target)
            if target_layer is not None and target_layer not in allowed(module):
                bad.append(f"{module} ({layer(module)}) imports {target} ({target_layer})")
    return sorted(set(bad))


def test_every_import_runs_down_the_layers():
    modules = list(all_modules())
    assert len(modules) > 50
    assert violations(modules) == []


@pytest.mark.parametrize(
    "module, source, expected",
    [
        (
            "telefmg.driver.device",
            "from hil_sim.simulator import Simulator\n",
            "telefmg.driver.device (driver) imports hil_sim.simulator",
        ),
        ("telefmg.cli", "def f():\n    import model_export.cli\n", "imports model_export.cli (models)"),
        ("telefmg.protocol.framing", "from ..driver.frames import Frames\n", "imports telefmg.driver.frames (driver)"),
        (
            "hil_sim.dataset",
            "from model_export.data import Session\n",
            "hil_sim.dataset (emulator) imports model_export",
        ),
        ("teleop.retarget", "from hil_sim.scenarios import GRASPS\n", "teleop.retarget (teleop) imports hil_sim"),
        ("model_export.train", "from research.lag import pose_lag_ms\n", "imports research.lag (research)"),
    ],
)
def test_a_wrong_arrow_is_found(tmp_path, module, source, expected):
    path = tmp_path / (module.rsplit(".", 1)[-1] + ".py")
    path.write_text(source)
    found = violations([(module, path)])
    assert len(found) == 1 and expected in found[0]


def test_the_demo_may_run_the_emulator():
    assert "emulator" in allowed("teleop.demo") and "emulator" not in allowed("teleop.pipeline")


RANK = {"protocol": 0, "driver": 1, "emulator": 2, "models": 2, "view": 2, "teleop": 3, "research": 4}


def subprocess_edges(path: Path, module: str) -> list[str]:
    """Commands run in another process: each `run_command(..., provider=P)` must not reach a layer above
    its caller's, and the telefmg CLI must not be started any other way (a raw subprocess call)."""
    bad = []
    for node in ast.walk(ast.parse(path.read_text(), str(path))):
        if not isinstance(node, ast.Call):
            continue
        name = node.func.attr if isinstance(node.func, ast.Attribute) else getattr(node.func, "id", "")
        if name == "run_command":
            provider = next((k.value.value for k in node.keywords if k.arg == "provider"), None)
            target = layer(provider or "")
            if target is None or RANK[target] > RANK[layer(module)]:
                bad.append(f"{module} ({layer(module)}) runs a command of {provider} ({target})")
        elif name in ("run", "Popen", "call", "check_call", "check_output") and module != "telefmg.subcommand":
            text = ast.unparse(node)
            if "telefmg.cli" in text or 'with_name("telefmg")' in text or "with_name('telefmg')" in text:
                bad.append(f"{module} starts the telefmg CLI itself: use telefmg.subcommand.run_command")
    return bad


def test_every_subprocess_edge_is_named_and_runs_sideways_or_down():
    bad = [b for module, path in all_modules() for b in subprocess_edges(path, module)]
    assert bad == []


@pytest.mark.parametrize(
    "module, source, expected",
    [
        (
            "telefmg.driver.device",
            "run_command('calibrate', provider='model_export')\n",
            "runs a command of model_export",
        ),
        (
            "hil_sim.dataset",
            "subprocess.run([sys.executable, '-m', 'telefmg.cli', 'train'])\n",
            "starts the telefmg CLI",
        ),
    ],
)
def test_a_wrong_subprocess_edge_is_found(tmp_path, module, source, expected):
    path = tmp_path / "m.py"
    path.write_text(source)
    found = subprocess_edges(path, module)
    assert len(found) == 1 and expected in found[0]


# The rooms of the driver's package, each allowed what it may import of the others. The base rooms
# hold what every room uses: the error family, the figures file, progress, a sibling's command.
BASE_ROOMS = {"errors", "figures", "progress", "subcommand"}
ROOMS = {
    "protocol": {"protocol"},
    "base": {"base"},
    "hand": {"base", "protocol", "hand"},
    "driver": {"base", "protocol", "driver"},
    "recording": {"base", "protocol", "driver", "hand", "recording"},
    "inference": {"base", "protocol", "driver", "hand", "inference"},
    "facade": {"base", "protocol", "driver"},  # telefmg itself: telefmg.open, Band, Frames ...
    "selftest": {"base", "protocol", "driver", "selftest"},
    "importing": {"base", "recording", "importing"},
    "cli": {"base", "protocol", "driver", "hand", "recording", "inference", "selftest", "importing", "facade", "cli"},
}


def room(module: str) -> str | None:
    parts = module.split(".")
    if parts[0] != "telefmg":
        return None
    if len(parts) == 1:
        return "facade"
    return "base" if parts[1] in BASE_ROOMS else parts[1]


def room_violations(modules) -> list[str]:
    bad = []
    for module, path in modules:
        if room(module) is None:
            continue
        for target in imports_of(path, module):
            target_room = room(target)
            if target_room is None:
                continue
            if target_room not in ROOMS or target_room not in ROOMS[room(module)]:
                bad.append(f"{module} ({room(module)}) imports {target} ({target_room})")
    return sorted(set(bad))


def test_every_room_of_the_driver_is_known_and_imports_down():
    modules = list(all_modules())
    rooms = {room(m) for m, _ in modules if room(m) is not None}
    assert rooms == set(ROOMS)
    assert room_violations(modules) == []


def is_command_module(module: str) -> bool:
    parts = module.split(".")
    return "cli" in parts[1:] or parts[0] == "research"  # the studies are commands: python -m research.NAME


def command_imports(modules) -> list[str]:
    bad = []
    for module, path in modules:
        if is_command_module(module):
            continue
        bad += [
            f"{module} imports the command module {t}" for t in imports_of(path, module) if "cli" in t.split(".")[1:]
        ]
    return sorted(set(bad))


def test_no_library_module_imports_a_command_module():
    assert command_imports(all_modules()) == []


def test_every_room_is_a_package_with_its_docstring_and_api():
    root = PACKAGES["telefmg"]
    for sub in sorted(p for p in root.iterdir() if p.is_dir() and (p / "__init__.py").exists()):
        tree = ast.parse((sub / "__init__.py").read_text())
        assert ast.get_docstring(tree), f"{sub.name}/__init__.py says what the room holds"
        names = [t.id for n in tree.body if isinstance(n, ast.Assign) for t in n.targets if isinstance(t, ast.Name)]
        assert "__all__" in names, f"{sub.name}/__init__.py has an __all__"


@pytest.mark.parametrize(
    "module, source, expected",
    [
        ("telefmg.driver.channel", "from ..inference import make_runner\n", "imports telefmg.inference (inference)"),
        ("telefmg.hand.poses", "from telefmg.driver import open\n", "(hand) imports telefmg.driver (driver)"),
        ("telefmg.inference.live", "from telefmg.cli.infer import band_for\n", "imports telefmg.cli.infer (cli)"),
    ],
)
def test_a_wrong_arrow_between_rooms_is_found(tmp_path, module, source, expected):
    path = tmp_path / "m.py"
    path.write_text(source)
    found = room_violations([(module, path)])
    assert len(found) == 1 and expected in found[0]


def test_a_library_importing_a_command_module_is_found(tmp_path):
    path = tmp_path / "m.py"
    path.write_text("def f():\n    from telefmg.cli.on_device import read_blob\n")
    assert command_imports([("teleop.pipeline", path)]) == [
        "teleop.pipeline imports the command module telefmg.cli.on_device"
    ]
    assert command_imports([("teleop.cli", path)]) == []


def test_the_driver_has_no_import_circle_and_its_picture_is_current():
    """tools/house_map.py reads the same imports: no circle among the driver's modules, and
    docs/HOUSE.md shows the rooms and the arrows between them as they are (regenerate it with the tool
    when a room or an arrow between rooms changes; its line counts may lag)."""
    from tools.house_map import survey

    house = survey(PACKAGES["telefmg"])
    assert house["circles"] == []
    rows = [line.split("|")[1:-1] for line in (REPO / "docs" / "HOUSE.md").read_text().splitlines()]
    drawn_rooms = {r[0].strip() for r in rows if len(r) == 3 and r[2].strip().isdigit() and r[1].strip().isdigit()}
    drawn_arrows = {(r[0].strip(), r[1].strip()) for r in rows if len(r) == 3 and not r[1].strip().isdigit()}
    assert drawn_rooms == {room for room, _ in house["rooms"]}
    assert drawn_arrows - {("from", "to"), ("room", "modules"), ("---", "---")} == {
        (a, b) for a, b, _ in house["room_arrows"]
    }
