"""`telefmg sim` and `telefmg sim-dataset`, registered into the telefmg CLI."""

from __future__ import annotations

import argparse
import signal
import sys
import threading

from telefmg.cli.args import SEED, number, whole

from .scenarios import SCENARIOS
from .users import USER_NAMES_HELP, is_user_name

__all__ = ["register"]

MINUTES = number(above=0, hi=1e5, what="minutes")
SEVERITY = number(lo=0, hi=1, what="a severity")


def _user(text: str) -> str:
    if not is_user_name(text):
        raise argparse.ArgumentTypeError(f"unknown user {text!r}; choose {USER_NAMES_HELP}")
    return text


def _effect(text: str) -> tuple[str, float]:
    """NAME=VALUE: one non-ideality's strength, from off (0) to twice its sourced range's top."""
    from .realism import EFFECTS

    name, sep, value = text.partition("=")
    if not sep or name not in EFFECTS:
        raise argparse.ArgumentTypeError(f"{text!r}: give NAME=VALUE, NAME one of {', '.join(EFFECTS)}")
    e = EFFECTS[name]
    try:
        v = float(value)
    except ValueError:
        v = float("nan")
    if not 0.0 <= v <= 2 * e.high:
        raise argparse.ArgumentTypeError(f"{name} must be a number 0..{2 * e.high:g} ({e.unit}); got {value!r}")
    return name, v


def _severity(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--severity",
        type=SEVERITY,
        default=None,
        help="strength of the non-idealities, 0..1; left out: the fitted one in calibration.json",
    )
    p.add_argument(
        "--effect",
        type=_effect,
        action="append",
        default=None,
        metavar="NAME=VALUE",
        help="set one non-ideality's strength over the severity's, e.g. sweat_drift_sd=0 (repeatable; "
        "names and sourced ranges in hil_sim/README.md)",
    )


def register(sub: argparse._SubParsersAction[argparse.ArgumentParser]) -> None:
    p = sub.add_parser(
        "sim",
        help="run the emulated band and glove behind serial ports",
        description="Starts the band and glove (the real firmware core with a virtual forearm) and "
        "prints 'band: <port>' and 'glove: <port>', then runs until interrupted.",
    )
    p.add_argument("--user", default="train", type=_user, help=f"the virtual user: {USER_NAMES_HELP}")
    p.add_argument("--seed", type=SEED, default=0, help="seeds the session (band placement, motion, noise)")
    p.add_argument("--scenario", default="protocol", choices=SCENARIOS, help="what the virtual arm does")
    p.add_argument("--minutes", type=MINUTES, default=600.0, help="scenario length")
    p.add_argument(
        "--faults",
        default="",
        help="band link faults, e.g. loss=1,flip=0.5,garbage=1,stall=200@5,disconnect=10:2,noread=5:1,throttle=bt",
    )
    p.add_argument("--glove-faults", default="", help="glove link faults, same form as --faults")
    p.add_argument("--fast", action="store_true", help="virtual clock as fast as possible (lossless, for datasets)")
    p.add_argument(
        "--tcp",
        type=whole(1, 65534, "a TCP port"),
        default=None,
        metavar="PORT",
        help="serve on 127.0.0.1:PORT (band) and PORT+1 (glove) instead of ptys",
    )
    p.add_argument(
        "--firmware",
        default="native",
        choices=["native", "qemu"],
        help="native: core built for this PC; qemu: the Cortex-M7 image under qemu-system-arm",
    )
    p.add_argument("--no-glove", action="store_true", help="the band only")
    p.add_argument(
        "--replay",
        default="",
        metavar="FILE.h5",
        help="play a recording's counts through the firmware core instead of the virtual arm (docs/RECORDING.md)",
    )
    p.add_argument("--session", default="", help="with --replay: which session (default: the first)")
    p.add_argument(
        "--speed", type=number(above=0, hi=100, what="a speed"), default=1.0, help="with --replay: its clock, x"
    )
    p.add_argument("--loop", action="store_true", help="with --replay: start again at its end")
    _severity(p)
    p.add_argument("--fault-log", default=None, metavar="FILE", help="write the injected-fault log (JSON) on exit")
    p.set_defaults(func=run_sim)

    d = sub.add_parser(
        "sim-dataset",
        help="record labelled emulator sessions through the full path",
        description="Generates sessions in fast mode: firmware core, native port, host decoder, "
        "glove calibration; writes one HDF5 recording per user (see docs/RECORDING.md).",
    )
    d.add_argument("--out", required=True, help="output directory")
    d.add_argument("--user", default="train", type=_user, help=f"the virtual user: {USER_NAMES_HELP}")
    d.add_argument(
        "--users",
        type=whole(1, 100000, "a user count"),
        default=None,
        metavar="N",
        help="instead of --user: the first N members of the generated population (pop0 .. popN-1), one file each",
    )
    d.add_argument("--sessions", type=whole(1, 1000, "a session count"), default=5, help="sessions per user")
    d.add_argument("--minutes", type=MINUTES, default=10.0, help="minutes per session")
    d.add_argument("--rate", type=whole(1, 1000, "a rate in Hz"), default=40, help="Hz")
    d.add_argument("--scenario", default="protocol", choices=SCENARIOS, help="what the virtual arm does")
    d.add_argument("--seed", type=SEED, default=0, help="session s is seeded with seed x 1000 + s")
    d.add_argument("--force", action="store_true", help="overwrite an existing file")
    _severity(d)
    d.add_argument("--jobs", type=whole(1, 64, "a job count"), default=1, help="sessions generated in parallel")
    d.set_defaults(func=run_sim_dataset)

    g = sub.add_parser("sim-plot", help="PNG of one simulated session: 4x7 heatmaps over time beside the joint angles")
    g.add_argument("--out", default="docs/session.png", help="PNG to write")
    g.add_argument("--user", default="train", type=_user, help=f"the virtual user: {USER_NAMES_HELP}")
    g.add_argument("--seed", type=SEED, default=0, help="seeds the session")
    g.add_argument("--minutes", type=number(above=0, hi=60, what="minutes"), default=1.5, help="session length")
    g.add_argument("--scenario", default="protocol", choices=SCENARIOS, help="what the virtual arm does")
    g.set_defaults(func=run_sim_plot)


def run_sim(args: argparse.Namespace) -> int:
    from .qemu import QemuSimulator
    from .simulator import SimConfig, Simulator

    sim: Simulator | QemuSimulator
    if args.firmware == "qemu":
        sim = QemuSimulator(
            SimConfig(
                user=args.user,
                seed=args.seed,
                scenario=args.scenario,
                minutes=args.minutes,
                faults=args.faults,
                glove=False,
                severity=args.severity,
                effects=dict(args.effect or ()),
            )
        )
    else:
        cfg = SimConfig(
            user=args.user,
            seed=args.seed,
            scenario=args.scenario,
            minutes=args.minutes,
            realtime=not args.fast,
            faults=args.faults,
            glove_faults=args.glove_faults,
            link="tcp" if args.tcp is not None else "pty",
            tcp_port=args.tcp or 0,
            glove=not args.no_glove,
            severity=args.severity,
            effects=dict(args.effect or ()),
            replay=args.replay,
            replay_session=args.session,
            speed=args.speed,
            loop=args.loop,
        )
        sim = Simulator(cfg)
    for name in sim.devices:
        print(f"{name}: {sim.port(name)}", flush=True)
    done = threading.Event()
    signal.signal(signal.SIGTERM, lambda *_: done.set())
    sim.start()
    said_end = False
    try:
        while not done.wait(0.2):
            if sim.error is not None:
                print(f"telefmg: emulator stopped: {sim.error}", file=sys.stderr)
                return 1
            ended = getattr(sim.scenario, "ended", None)
            if ended is not None and not said_end and ended(getattr(sim, "t_s", 0.0)):
                said_end = True  # the band holds the last frame; --loop repeats the recording
                print(f"replay: {args.replay} ended; the band holds its last frame (--loop repeats it)", flush=True)
    except KeyboardInterrupt:
        pass
    finally:
        sim.stop()
        if args.fault_log:
            import json

            with open(args.fault_log, "w") as f:
                json.dump(sim.fault_logs(), f, indent=1)
    return 0


def run_sim_dataset(args: argparse.Namespace) -> int:
    from .dataset import generate_dataset
    from .users import population

    names = [u.name for u in population(args.users)] if args.users else [args.user]
    for name in names:
        path = generate_dataset(
            args.out,
            name,
            args.sessions,
            args.minutes,
            rate_hz=args.rate,
            scenario=args.scenario,
            seed=args.seed,
            force=args.force,
            progress=True,
            severity=args.severity,
            jobs=args.jobs,
            effects=dict(args.effect or ()),
        )
        print(path)
    return 0


def run_sim_plot(args: argparse.Namespace) -> int:
    from .plot import plot_session

    print(plot_session(args.out, args.user, args.seed, args.minutes, args.scenario))
    return 0
