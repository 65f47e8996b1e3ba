"""The motion library's section of REPORT.md: a row per cell (duration, pitch acceleration,
the user force against the floor, the bounds it rides) and plots of the user force over the
grid and of a few cells' joints (library.py builds the library)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure

from . import motion_file

DPI = 110
USERS = ("nominal", "user1", "user2", "user3")
COLOURS = {"nominal": "tab:blue", "user1": "tab:orange", "user2": "tab:green", "user3": "tab:red"}
JOINTS = {"hip sagittal": 8, "knee": 9, "ankle sagittal": 10}
PLOTTED_CELLS = (0.45, 0.60, 0.75)


def _f(x, digits=1):
    return "—" if x is None else f"{x:.{digits}f}"


def _short(bound: str) -> str:
    """`joint l_ankle_sagittal` -> `ankle sagittal`; the sides are mirror images."""
    kind, _, name = bound.partition(" ")
    name = name.removeprefix("l_").removeprefix("r_").replace("_", " ")
    return f"{kind} {name}".strip()


def _bounds(cell: dict) -> str:
    return ", ".join(sorted({_short(b) for b in cell.get("active_bounds", [])})) or "—"


def _plot_user_force(index: dict, path: Path) -> None:
    motions = sorted({c["motion"] for c in index["cells"]})
    fig = Figure(figsize=(5.2 * len(motions), 3.6), dpi=DPI, layout="constrained")
    axes = fig.subplots(1, len(motions), squeeze=False)[0]
    for ax, motion in zip(axes, motions):
        for user in USERS:
            cells = sorted((c for c in index["cells"] if c["motion"] == motion and c["user"] == user), key=lambda c: c["chair_height_m"])
            if not cells:
                continue
            h = [c["chair_height_m"] for c in cells]
            peak = [c.get("peak_user_force_hand_n", np.nan) if c["status"] == "solved" else np.nan for c in cells]
            floor = [np.nan if c.get("floor_hand_n") is None else c["floor_hand_n"] for c in cells]
            ax.plot(h, peak, marker="o", color=COLOURS[user], label=f"{user}: peak")
            ax.plot(h, floor, ls="--", color=COLOURS[user], label=f"{user}: floor")
            failed = [c["chair_height_m"] for c in cells if c["status"] != "solved"]
            ax.plot(failed, [0.0] * len(failed), ls="", marker="x", color=COLOURS[user], ms=9)
        ax.axhline(index["comfort_cap_hand_n"], color="0.3", lw=0.8, ls=":", label="comfort cap (Sec. V)")
        ax.set_title(motion, fontsize=9)
        ax.set_xlabel("chair height (m)")
        ax.set_ylabel("user force a hand (N)")
        ax.grid(alpha=0.3)
    axes[-1].legend(fontsize=6, ncol=2)
    fig.suptitle("Peak user force (solid) and the floor at lift-off with the margins (dashed); x: failed cell", fontsize=9)
    fig.savefig(path, format="png", metadata={"Software": None})


def _plot_joints(index: dict, directory: Path, path: Path, motion: str = "chair-to-stand", user: str = "nominal") -> None:
    fig = Figure(figsize=(11, 3.2), dpi=DPI, layout="constrained")
    axes = fig.subplots(1, len(JOINTS), squeeze=False)[0]
    for h in PLOTTED_CELLS:
        cell = next((c for c in index["cells"] if (c["motion"], c["user"], c["chair_height_m"]) == (motion, user, h)), None)
        if cell is None or cell["status"] != "solved":
            continue
        m = motion_file.read_motion(directory / cell["file"])
        t = np.concatenate([np.asarray(d["knots"]["t"]) for d in m["domains"]])
        q = np.hstack([np.asarray(d["knots"]["q"]) for d in m["domains"]])
        for ax, (name, row) in zip(axes, JOINTS.items()):
            ax.plot(t, np.degrees(q[row]), marker=".", label=f"{h:.2f} m")
            ax.set_title(name, fontsize=9)
            ax.set_xlabel("time (s)")
            ax.grid(alpha=0.3)
    axes[0].set_ylabel("deg")
    axes[-1].legend(fontsize=7)
    fig.suptitle(f"{motion}, {user}: the left leg's sagittal joints on three chairs", fontsize=9)
    fig.savefig(path, format="png", metadata={"Software": None})


def section(directory: Path, plots_dir: Path, report_dir: Path) -> str:
    """The library's section (markdown) and its plots under `plots_dir`; image links are
    relative to `report_dir`."""
    directory = Path(directory)
    index = json.loads((directory / "index.json").read_text())
    force_png, joints_png = plots_dir / "library_user_force.png", plots_dir / "library_joints.png"
    _plot_user_force(index, force_png)
    _plot_joints(index, directory, joints_png)
    cells = index["cells"]
    solved = [c for c in cells if c["status"] == "solved"]
    warm = sorted(c["build_time_s"] for c in solved if c.get("warm_start_from_m") is not None)
    lines = [
        "## The motion library",
        "",
        f"`{directory.name}/index.json`: {len(solved)} of {len(cells)} cells solved (both motions, "
        f"{len(index['heights_m'])} chair heights {index['heights_m'][0]:.2f}-{index['heights_m'][-1]:.2f} m, the Table 1 users), "
        f"built by `python -m exo_traj library` (trajectories/README.md). Where the floor with the margins is zero "
        f"a cell is planned without user force (cap 0) if IPOPT solves it so; else each hand's force is capped at "
        f"{index['comfort_cap_hand_n']:g} N (Sec. V) where the floor allows it, else at "
        f"{index['floor_factor']:g} x the floor; 'cap' is the cap that held (— : none). Warm-started cells' build "
        + (f"time: median {warm[len(warm) // 2]:.1f} s, max {warm[-1]:.1f} s." if warm else "time: none built warm."),
        "",
        "| motion | user | chair (m) | status | duration (s) | max abs pitch acc (deg/s²) | peak user force a hand (N) "
        "| floor a hand (N) | cap (N) | initial knee min (deg) | build (s) | bounds ridden |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|",
    ]
    for c in sorted(cells, key=lambda c: (c["motion"], USERS.index(c["user"]) if c["user"] in USERS else 9, c["chair_height_m"])):
        ok = c["status"] == "solved"
        lines.append(
            f"| {c['motion']} | {c['user']} | {c['chair_height_m']:.2f} | {c['status'] if ok else 'failed: ' + c.get('reason', '')} | "
            f"{_f(c.get('duration_s'), 2)} | {_f(c.get('max_abs_pitch_acc_deg_s2'), 0)} | {_f(c.get('peak_user_force_hand_n'))} | "
            f"{_f(c.get('floor_hand_n'))} | {_f(c.get('user_force_cap_hand_n'))} | {_f(c.get('initial_knee_min_deg'), 0)} | "
            f"{_f(c.get('build_time_s'), 0)} | {_bounds(c) if ok else '—'} |"
        )
    rel = lambda p: p.relative_to(report_dir).as_posix()  # noqa: E731
    lines += [
        "",
        f"![Peak user force and the floor over the grid]({rel(force_png)})",
        "",
        f"![Joints of three cells]({rel(joints_png)})",
        "",
    ]
    return "\n".join(lines)
