"""`telefmg sim-plot`: one simulated session as a picture: 4x7 pressure heatmaps at moments of the
session, all 28 channels over time, and the virtual hand's joint angles beside them."""

from __future__ import annotations

import numpy as np

from telefmg.hand.joints import JOINT_NAMES

from .dataset import run_session

__all__ = ["plot_session"]


def plot_session(
    path: str, user: str = "train", seed: int = 0, minutes: float = 1.0, scenario: str = "protocol"
) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    band, _, truth, _ = run_session(user, seed, minutes, 40, scenario)
    applied = (band.flags & 0x04) != 0
    t = band.t_device_us[applied] / 1e6
    cal = band.calibrated[applied]
    ang = truth[applied]
    fig = plt.figure(figsize=(13, 8))
    gs = fig.add_gridspec(3, 6, height_ratios=[1.0, 1.6, 1.6])
    snaps = np.linspace(0, len(t) - 1, 6).astype(int)
    vmax = np.percentile(np.abs(cal), 99)
    for k, i in enumerate(snaps):
        ax = fig.add_subplot(gs[0, k])
        ax.imshow(cal[i].reshape(4, 7), cmap="coolwarm", vmin=-vmax, vmax=vmax)
        ax.axhline(1.5, color="k", lw=1.5)
        ax.set_title(f"t = {t[i]:.0f} s", fontsize=9)
        ax.set_xticks([])
        ax.set_yticks([0.5, 2.5], ["upper", "lower"], fontsize=7)
    ax = fig.add_subplot(gs[1, :])
    im = ax.imshow(
        cal.T,
        aspect="auto",
        cmap="coolwarm",
        vmin=-vmax,
        vmax=vmax,
        extent=(float(t[0]), float(t[-1]), 27.5, -0.5),
        interpolation="nearest",
    )
    for r in (6.5, 13.5, 20.5):
        ax.axhline(r, color="k", lw=0.6 if r != 13.5 else 1.5)
    ax.set_ylabel("channel (row-major 4x7)")
    ax.set_title(f"Calibrated pressure (counts above the relaxed baseline), user {user}, scenario {scenario}")
    fig.colorbar(im, ax=ax, pad=0.01, fraction=0.03)
    ax = fig.add_subplot(gs[2, :])
    for j in range(10):
        ax.plot(t, ang[:, j], lw=1, label=JOINT_NAMES[j], ls="-" if j < 5 else "--")
    ax.set_xlim(t[0], t[-1])
    ax.set_xlabel("time (s)")
    ax.set_ylabel("joint angle (deg)")
    ax.legend(ncol=5, fontsize=7, loc="upper right")
    fig.tight_layout()
    fig.savefig(path, dpi=90)
    plt.close(fig)
    return path
