"""Analyse a perturbed closed-loop sit-to-stand run against the nominal one, with the `exo` wheel.

Simulates the nominal run and a perturbed one (by default: 15 N m of spasticity on the right
knee) side by side in a thread pool (`exo.simulate` releases the GIL, so both run at once),
prints their verdicts and plots into OUT_DIR:

- tracking_error.png: the largest |y| of the virtual constraints (SU) and set-point outputs
  (SP) over time, the stages shaded;
- pitch_acceleration.png: the torso pitch acceleration against the comfort band of Section V-1;
- contact_forces.png: the vertical forces on the right foot, the left foot and the chair, and
  the feet's friction use max(|F_x|, |F_y|) / (mu F_z / sqrt 2) (eq. 9: at most 1).

Usage:
    python examples/analyse_run.py OUT_DIR [--user user1] [--spasticity right:15]
        [--torque-deficiency right] [--user-force zero] [--chair-height 0.55] [--duration 2]

The option strings are those of `exo-sim stand`.
"""

import argparse
import sys
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

import exo  # noqa: E402

# The nominal user's comfort band of the torso pitch acceleration, deg/s^2 (Section V-1; the
# success rule of exo-sim, README "Success").
PITCH_ACC_BAND_DEG_S2 = (-660.0, 494.0)
STAGE_COLOURS = {"sitting": "#f0e6d2", "stand1": "#dde8f3", "stand2": "#e3f1df", "stopping": "#eeeeee"}


def parse_args(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("out_dir", type=Path, help="directory for the PNG files (created if needed)")
    p.add_argument("--motion", default="chair-to-stand", help="chair-to-stand or chair-to-crouch-to-stand")
    p.add_argument("--user", default="nominal", help="plant model: nominal, user1, user2, user3 or a URDF path")
    p.add_argument("--spasticity", default="right:15", help="left|right|both[:NM]; 'none' for no spasticity")
    p.add_argument("--torque-deficiency", default=None, help="MOTORS[:FRACTION], e.g. right or r_knee:0.2")
    p.add_argument("--user-force", default="nominal", help="nominal, zero or a factor on zeta*")
    p.add_argument("--chair-height", type=float, default=None, help="m (default: the motion's)")
    p.add_argument("--duration", type=float, default=None, help="simulated time, s (default: motion + 1 s)")
    return p.parse_args(argv)


def shade_stages(ax, run):
    """Shades the controller's stages of `run` behind the curves of `ax`."""
    t, phase = run.t, run.phase
    start = 0
    for k in range(1, len(t) + 1):
        if k == len(t) or phase[k] != phase[start]:
            ax.axvspan(t[start], t[k - 1], color=STAGE_COLOURS.get(str(phase[start]), "white"), lw=0, zorder=0)
            start = k


def plot_tracking_error(runs, path):
    fig, ax = plt.subplots(figsize=(9, 4))
    shade_stages(ax, runs["perturbed"])
    for label, run in runs.items():
        ax.semilogy(run.t, np.maximum(run.tracking_error, 1e-12), label=label)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("max |y| (output units)")
    ax.set_title("Tracking error of the stage's outputs (stages of the perturbed run shaded)")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_pitch_acceleration(runs, path):
    fig, ax = plt.subplots(figsize=(9, 4))
    shade_stages(ax, runs["perturbed"])
    for label, run in runs.items():
        ax.plot(run.t, np.degrees(run.qddot[:, 4]), label=label, lw=1)
    for bound in PITCH_ACC_BAND_DEG_S2:
        ax.axhline(bound, color="k", ls="--", lw=0.8)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("torso pitch acceleration (deg/s$^2$)")
    ax.set_title("Torso pitch acceleration and the comfort band")
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def plot_contact_forces(runs, mu_feet, path):
    fig, (ax_f, ax_mu) = plt.subplots(2, 1, figsize=(9, 7), sharex=True)
    styles = {"nominal": ":", "perturbed": "-"}
    for label, run in runs.items():
        g = run.gamma
        ls = styles.get(label, "-")
        ax_f.plot(run.t, g[:, 2], ls, color="C0", label=f"right foot Fz ({label})")
        ax_f.plot(run.t, g[:, 8], ls, color="C1", label=f"left foot Fz ({label})")
        ax_f.plot(run.t, g[:, 14], ls, color="C2", label=f"chair Fz ({label})")
        for foot, colour in ((0, "C0"), (6, "C1")):
            fz = g[:, foot + 2]
            tangential = np.maximum(np.abs(g[:, foot]), np.abs(g[:, foot + 1]))
            use = np.where(fz > 1.0, tangential / (mu_feet * np.maximum(fz, 1e-9) / np.sqrt(2)), np.nan)
            ax_mu.plot(run.t, use, ls, color=colour, lw=1)
    ax_f.set_ylabel("vertical force (N)")
    ax_f.set_title("Contact forces of the plant")
    ax_f.legend(fontsize=7, ncol=2)
    ax_mu.axhline(1.0, color="k", ls="--", lw=0.8, label="friction limit (eq. 9)")
    ax_mu.set_ylabel("feet max(|Fx|, |Fy|) / (mu Fz / sqrt 2)")
    ax_mu.set_xlabel("t (s)")
    ax_mu.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def main(argv=None):
    args = parse_args(sys.argv[1:] if argv is None else argv)
    common = dict(motion=args.motion, chair_height=args.chair_height, duration=args.duration)
    perturbed = dict(
        common,
        user=args.user,
        user_force=args.user_force,
        spasticity=None if args.spasticity in (None, "none") else args.spasticity,
        torque_deficiency=args.torque_deficiency,
    )
    with ThreadPoolExecutor(max_workers=2) as pool:
        futures = {"nominal": pool.submit(exo.simulate, **common), "perturbed": pool.submit(exo.simulate, **perturbed)}
        runs = {label: f.result() for label, f in futures.items()}
    for label, run in runs.items():
        s = run.summary
        verdict = "SUCCESS" if s["success"] else "FAILED: " + "; ".join(s["failures"])
        print(
            f"{label}: {s['motion']} on {s['user']}, spasticity {s['spasticity']}, "
            f"deficiency {s['torque_deficiency']}, user force {s['user_force']}: {verdict}"
        )
        print(
            f"  max tracking error {s['max_tracking_error']:.3e}, pitch acc "
            f"{s['min_pitch_acc_deg_s2']:.0f} .. {s['max_pitch_acc_deg_s2']:.0f} deg/s^2, "
            f"lift-off {s['lift_off_s']}"
        )
    args.out_dir.mkdir(parents=True, exist_ok=True)
    mu_feet = runs["perturbed"].motion.meta["friction"]["mu_feet"]
    files = [args.out_dir / n for n in ("tracking_error.png", "pitch_acceleration.png", "contact_forces.png")]
    plot_tracking_error(runs, files[0])
    plot_pitch_acceleration(runs, files[1])
    plot_contact_forces(runs, mu_feet, files[2])
    print("wrote " + ", ".join(str(f) for f in files))
    return 0


if __name__ == "__main__":
    sys.exit(main())
