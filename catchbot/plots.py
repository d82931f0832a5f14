"""Figures of one catch like the thesis's Figs. 6.15-6.20 (matplotlib, headless)."""

from pathlib import Path

import numpy as np
from matplotlib.figure import Figure  # no pyplot: no backend is switched, no window opened

from catchbot.kinematics import JOINT_NAMES


def _mark_events(ax, r):
    for t, label, style in ((r.catch_time_s, "catch", "--"), (r.release_time_s, "release", ":")):
        if t is not None:
            ax.axvline(t, color="k", ls=style, lw=0.8, label=label)


def plot_catch(run, out_dir: Path) -> list[Path]:
    """Writes position_error.png, orientation_error.png, torques.png and torques_catch.png."""
    out_dir = Path(out_dir)
    out_dir.mkdir(parents=True, exist_ok=True)
    r, t = run.result, run.t
    written = []

    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    for k, name in enumerate("xyz"):
        ax.plot(t, 1e3 * run.position_error_xyz[:, k], lw=1, label=f"{name}_W")
    ax.plot(t, 1e3 * run.position_error, "k", lw=1.2, label="3-D distance")
    _mark_events(ax, r)
    ax.set(xlabel="time (s)", ylabel="palm position error (mm)",
           title=f"Position error (actual - desired), max {r.max_position_error_mm:.1f} mm, "
                 f"mean {r.mean_position_error_mm:.2f} mm (cf. Fig. 6.15)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    written.append(out_dir / "position_error.png")
    fig.savefig(written[-1], dpi=110, bbox_inches="tight")

    fig = Figure(figsize=(8, 4))
    ax = fig.subplots()
    for k, name in enumerate(("theta", "phi", "gamma")):
        ax.plot(t, np.degrees(run.euler_error[:, k]), lw=1, label=name)
    ax.plot(t, np.degrees(run.geodesic_error), "k", lw=1.2, label="geodesic")
    _mark_events(ax, r)
    ax.set(xlabel="time (s)", ylabel="orientation error (deg)",
           title=f"Orientation error (ZXZ Euler angles), max {r.max_orientation_error_deg:.2f} "
                 f"deg (cf. Fig. 6.16)")
    ax.legend(loc="upper right", fontsize=8)
    ax.grid(alpha=0.3)
    written.append(out_dir / "orientation_error.png")
    fig.savefig(written[-1], dpi=110, bbox_inches="tight")

    for name, window, fig_no in (("torques", None, "6.17-6.18"),
                                 ("torques_catch", 0.25, "6.19-6.20")):
        fig = Figure(figsize=(8, 6))
        axes = fig.subplots(2, 1, sharex=True)
        sel = np.ones(len(t), dtype=bool)
        if window is not None and r.impact_time_s is not None:
            sel = (t >= r.impact_time_s - 0.05) & (t <= r.impact_time_s + window)
        for k in range(6):
            ax = axes[k // 3]
            ax.plot(t[sel], run.torque[sel, k], lw=1, label=f"{k + 1} {JOINT_NAMES[k]}")
        for ax in axes:
            _mark_events(ax, r)
            ax.set_ylabel("torque (N m)")
            ax.legend(loc="upper right", fontsize=8)
            ax.grid(alpha=0.3)
        axes[-1].set_xlabel("time (s)")
        if window is not None and sel.any():
            axes[-1].set_xlim(t[sel][0], t[sel][-1])
        axes[0].set_title(f"Actuator torques{' during the catch' if window else ''} "
                          f"(cf. Figs. {fig_no})")
        written.append(out_dir / f"{name}.png")
        fig.savefig(written[-1], dpi=110, bbox_inches="tight")
    return written
