"""Command line of exo_traj.

    python -m exo_traj optimise chair-to-stand --user nominal --chair-height 0.6 \\
        --out trajectories/chair_to_stand.mcap
    python -m exo_traj optimise chair-to-crouch-to-stand --out trajectories/chair_to_crouch_to_stand.mcap
    python -m exo_traj report trajectories/chair_to_stand.mcap ... --out trajectories \\
        [--notes trajectories/report_notes.md]
    python -m exo_traj statics --user nominal [--chair-height 0.6 ...] [--cop-margin 0.02] [--joint-margin 1]
    python -m exo_traj library [--jobs 2 | --backend ray [--address ray://HOST:PORT]] [--out trajectories/library]
        [--user U ...] [--motion M ...]

`optimise` solves the motion's NLP (transcription.py, motions.py), designs its virtual
constraints, solves again on their Bezier outputs (bezier_stage.py; linear outputs only, with
`--outputs moving` the least-squares Bezier fit of the first solution is written instead) and
writes the MCAP motion file (trajectories/README.md). `statics` prints the physical floor of
the user's force at lift-off (statics.py) by chair height. `library` builds (or resumes) the
motion library over chair heights and users (library.py).
Exit status 0 on success, 1 when IPOPT fails or the input is invalid, 2 on a usage error.
"""

from __future__ import annotations

import os

# One BLAS thread, as the tests (tests/python/conftest.py) and scripts/bench-motions run, before
# numpy loads: the committed motions were made so, the virtual-constraint design amplifies the
# last bits a threaded BLAS moves, and on 2 cores the threaded design step took 24-62 s against
# 10 s (benches/README.md, "The motion library"). An explicit setting is kept.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

import argparse
import importlib.util
import math
import sys
import time
from pathlib import Path

import exo

from . import bezier_stage, library, library_report, motion_file, motions, pipeline, poses, report, statics
from .coordinates import ACTUATED_JOINTS
from .transcription import ROOT, HybridProblem, Settings
from .virtual_constraints import make_shaping


def _users() -> dict:
    """Table 1's users, as assets/generate.py writes them: name -> (URDF, mass kg, height m)."""
    spec = importlib.util.spec_from_file_location("exo_assets_generate", ROOT / "assets" / "generate.py")
    gen = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(gen)
    users = {}
    for stem, _, mass, height in gen.USERS:
        key = stem.removeprefix("exo_")
        users[key] = (ROOT / "assets" / "urdf" / f"{stem}.urdf", mass, height)
    return users


def _knots(text: str) -> tuple[int, ...]:
    try:
        knots = tuple(int(k) for k in text.split(","))
    except ValueError:
        raise argparse.ArgumentTypeError(f"knots must be comma-separated integers, got {text!r}") from None
    if any(k < 3 for k in knots):
        raise argparse.ArgumentTypeError(f"every domain needs at least 3 knots, got {text!r}")
    return knots


def _settings(command: str, user: str, chair_heights) -> Settings | None:
    """The problem settings of `user` (Table 1) at the first of `chair_heights`; None, with the
    message on stderr, if the user is unknown or a height is outside 0.3-1.0 m."""
    users = _users()
    if user not in users:
        print(f"{command}: unknown user {user!r} (known: {', '.join(users)})", file=sys.stderr)
        return None
    for h in chair_heights:
        if not 0.3 <= h <= 1.0:
            print(f"{command}: --chair-height {h} m is outside 0.3-1.0 m", file=sys.stderr)
            return None
    urdf, mass, height = users[user]
    return Settings(urdf=urdf, user_name=user, user_mass=mass, user_height=height, chair_height=chair_heights[0])


def _margins(settings: Settings, args) -> str | None:
    """Applies optimise's margin options to `settings`; the message of a bad one, else None."""
    if not 0.0 <= args.joint_margin <= 5.0:
        return f"--joint-margin {args.joint_margin} deg is outside 0-5 deg"
    for name in ("torque_share", "friction_share"):
        value = getattr(args, name)
        if not 0.5 <= value <= 1.0:
            return f"--{name.replace('_', '-')} {value} is outside 0.5-1"
    if args.user_force_cap is not None and not args.user_force_cap > 0.0:
        return f"--user-force-cap {args.user_force_cap} N is not positive"
    settings.joint_margin = math.radians(args.joint_margin)
    settings.torque_share = args.torque_share
    settings.friction_share = args.friction_share
    settings.user_force_cap_n = args.user_force_cap
    return None


def _settings_with_margins(command: str, user: str, chair_heights, args) -> Settings | None:
    """`_settings` with the margin options applied; None, with the message on stderr, if
    either is bad."""
    settings = _settings(command, user, chair_heights)
    if settings is None:
        return None
    error = _margins(settings, args)
    if error is not None:
        print(f"{command}: {error}", file=sys.stderr)
        return None
    return settings


def optimise(args) -> int:
    settings = _settings_with_margins("optimise", args.user, [args.chair_height], args)
    if settings is None:
        return 1
    build = motions.MOTIONS[args.motion]
    spec = build(args.knots) if args.knots else build()
    if len(spec.domains) != len(args.knots or spec.domains):
        print(f"optimise: {args.motion} has {len(spec.domains)} domains, --knots gives {len(args.knots)}", file=sys.stderr)
        return 1
    t0 = time.perf_counter()
    problem = HybridProblem(spec, settings)
    bounds = [(problem.limits["joints"][j]["opt_lower_rad"], problem.limits["joints"][j]["opt_upper_rad"]) for j in ACTUATED_JOINTS]
    seated = poses.seated(problem.dyn, settings.chair_height, bounds)
    standing = poses.standing(problem.dyn, bounds)
    try:
        out = problem.solve(seated, standing, print_level=args.print_level)
    except RuntimeError as err:
        print(f"optimise: IPOPT failed on {args.motion}: {err}", file=sys.stderr)
        return 1
    shaping = make_shaping(problem.dyn, quadratic=args.outputs)
    if args.outputs == "linear":  # the Bezier stage (bezier_stage.py) takes linear outputs
        stage1 = out
        try:
            problem, out, shaping = bezier_stage.refine(problem, stage1, shaping, print_level=args.print_level)
        except RuntimeError as err:
            print(f"optimise: IPOPT failed on the Bezier stage of {args.motion}: {err}", file=sys.stderr)
            return 1
        out["stage1"] = {k: stage1[k] for k in ("status", "iterations", "objective", "solve_time_s")}
    motion = pipeline.motion_dict(problem, out, shaping)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    motion_file.write_motion(args.out, motion)
    total = time.perf_counter() - t0
    durations = ", ".join(f"{d} {out[d]['T']:.2f} s" for d in out["domains"])
    if "stage1" in out:
        s1 = out["stage1"]
        print(f"{args.motion}: trapezoidal stage {s1['status']}, {s1['iterations']} iterations, IPOPT {s1['solve_time_s']:.1f} s, objective {s1['objective']:.4f}")
    print(
        f"{args.motion}: {out['status']}, {out['iterations']} iterations, IPOPT {out['solve_time_s']:.1f} s, "
        f"total {total:.1f} s; objective {out['objective']:.4f}; {durations} -> {args.out}"
    )
    return 0


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(prog="python -m exo_traj", description=__doc__.split("\n\n")[0])
    sub = parser.add_subparsers(dest="command", required=True)
    opt = sub.add_parser("optimise", help="solve a nominal motion and write its MCAP file")
    opt.add_argument("motion", choices=sorted(motions.MOTIONS))
    opt.add_argument("--user", default="nominal", help="nominal, user1, user2 or user3 (Table 1)")
    opt.add_argument("--chair-height", type=float, default=0.6, help="m (default 0.6)")
    opt.add_argument("--knots", type=_knots, default=None, help="knots per domain, e.g. 11,26 (default: the motion's)")
    opt.add_argument("--out", type=Path, required=True, help="MCAP file to write")
    opt.add_argument(
        "--outputs",
        choices=["linear", "moving"],
        default="linear",
        help="virtual constraints h0 = H0 q, or with quadratic terms on the moving coordinates when standing",
    )
    opt.add_argument("--print-level", type=int, default=0, help="IPOPT print level (0-12)")
    _margin_options(opt)
    rep = sub.add_parser("report", help="write REPORT.md and plots of motion files")
    rep.add_argument("motions", nargs="+", type=Path, help="motion MCAP files")
    rep.add_argument("--out", type=Path, required=True, help="directory of REPORT.md and plots/")
    rep.add_argument("--notes", type=Path, default=NOTES, help=f"markdown notes (default {NOTES.relative_to(ROOT)})")
    rep.add_argument("--library", type=Path, default=None, help="add the motion library's section (e.g. trajectories/library)")
    sta = sub.add_parser("statics", help="the least user force at lift-off over every seated posture (the physical floor)")
    sta.add_argument("--user", default="nominal", help="nominal, user1, user2 or user3 (Table 1)")
    sta.add_argument(
        "--chair-height", type=float, action="append", default=None, help="m (repeatable; default: the table over 0.45-0.75 m by 0.05)"
    )
    sta.add_argument(
        "--cop-margin", type=float, default=0.0, help="each foot's CoP this far inside its sole, m (default 0: the physical floor)"
    )
    sta.add_argument(
        "--joint-margin", type=float, default=0.0, help="the joints this far inside Table 7's bounds, deg (default 0: the physical floor)"
    )
    sta.add_argument("--urdf", type=Path, default=None, help="another model of the user (e.g. assets/generate.py --sole-* --out DIR)")
    lib = sub.add_parser("library", help="build or resume the motion library (both motions, chair heights x users)")
    lib.add_argument("--jobs", type=int, default=os.cpu_count() or 1, help="local processes (default: the CPU count)")
    lib.add_argument("--backend", choices=("local", "ray"), default="local", help="local processes (--jobs) or Ray tasks, a chain each")
    lib.add_argument("--address", default=None, help="the Ray instance (ray://HOST:PORT; default a new local one)")
    lib.add_argument("--out", type=Path, default=library.LIBRARY_DIR, help="library directory (default trajectories/library)")
    lib.add_argument("--user", action="append", default=None, help="a Table 1 user (repeatable; default: all four)")
    lib.add_argument("--motion", action="append", default=None, choices=sorted(motions.MOTIONS), help="repeatable; default both")
    lib.add_argument("--chair-height", type=float, action="append", default=None, help="m (repeatable; default the library's grid)")
    lib.add_argument("--knots", type=_knots, default=None, help="knots per domain (default: the motion's)")
    _margin_options(lib)
    args = parser.parse_args(argv)
    if args.command == "optimise":
        return optimise(args)
    if args.command == "library":
        return build_library(args)
    if args.command == "statics":
        return print_statics(args)
    return write_report(args)


def build_library(args) -> int:
    users = args.user or list(_users())
    heights = sorted(args.chair_height or library.HEIGHTS)
    if library.ROOT_HEIGHT not in heights:
        print(f"library: the heights must include the root, {library.ROOT_HEIGHT} m", file=sys.stderr)
        return 1
    if args.jobs < 1:
        print(f"library: --jobs {args.jobs} must be at least 1", file=sys.stderr)
        return 1
    chains = []
    for user in users:
        settings = _settings_with_margins("library", user, heights, args)
        if settings is None:
            return 1
        chains += [(m, settings) for m in (args.motion or sorted(motions.MOTIONS))]
    t0 = time.perf_counter()
    log = lambda line: print(line, flush=True)  # noqa: E731
    index = library.build(chains, args.out, args.jobs, heights, args.knots, log=log, backend=args.backend, address=args.address)
    cells = index["cells"]
    failed = [c for c in cells if c["status"] != "solved"]
    built = sorted(c["build_time_s"] for c in cells if c["status"] == "solved" and c.get("warm_start_from_m") is not None)
    median = f"{built[len(built) // 2]:.1f} s" if built else "-"
    workers = "Ray" if args.backend == "ray" else f"{args.jobs} processes"
    print(
        f"library: {len(cells) - len(failed)} of {len(cells)} cells solved in {time.perf_counter() - t0:.0f} s on {workers} "
        f"(warm-started cells: median {median}) -> {args.out / library.INDEX}"
    )
    for c in failed:
        print(f"library: {c['motion']} {c['user']} {c['chair_height_m']:.2f} m failed: {c['reason']}", file=sys.stderr)
    return 1 if failed else 0


def _margin_options(parser) -> None:
    """The optimisation's margins to the bounds (transcription.Settings; defaults: its own)."""
    d = Settings()
    parser.add_argument(
        "--joint-margin", type=float, default=math.degrees(d.joint_margin), help="the joints this far inside Table 7's bounds, deg"
    )
    parser.add_argument("--torque-share", type=float, default=d.torque_share, help="the share of Table 8's torques the motion may use")
    parser.add_argument(
        "--friction-share", type=float, default=d.friction_share, help="the share of the feet's and chair's friction cones the motion may use"
    )
    parser.add_argument("--user-force-cap", type=float, default=d.user_force_cap_n, help="each hand's force at most this, N (default: none)")


TABLE_HEIGHTS = [0.45, 0.50, 0.55, 0.60, 0.65, 0.70, 0.75]


def print_statics(args) -> int:
    """The floor at each chair height as a Markdown table."""
    heights = args.chair_height or TABLE_HEIGHTS
    settings = _settings("statics", args.user, heights)
    if settings is None:
        return 1
    if not 0.0 <= args.cop_margin < 0.06:
        print(f"statics: --cop-margin {args.cop_margin} m is outside 0-0.06 m (the sole is 0.13 m wide)", file=sys.stderr)
        return 1
    if not 0.0 <= args.joint_margin <= 5.0:
        print(f"statics: --joint-margin {args.joint_margin} deg is outside 0-5 deg", file=sys.stderr)
        return 1
    if args.urdf is not None:
        if not args.urdf.is_file():
            print(f"statics: --urdf {args.urdf}: no such file", file=sys.stderr)
            return 1
        settings.urdf = args.urdf
    try:
        floors = statics.table(settings, heights, args.cop_margin, math.radians(args.joint_margin))
    except RuntimeError as err:
        print(f"statics: {err}", file=sys.stderr)
        return 1
    model = args.urdf or settings.urdf.relative_to(ROOT)
    print(
        f"The least user force at lift-off ({args.user}, {model}, each foot's CoP {100 * args.cop_margin:g} cm inside its sole, "
        f"the joints {args.joint_margin:g} deg inside Table 7):\n"
    )
    print(statics.markdown(floors))
    return 0


NOTES = ROOT / "trajectories" / "report_notes.md"


def read_notes(path: Path) -> dict:
    """The notes file: free text before the first `## ` heading is dropped; a `## benchmark`
    section becomes the report's benchmark section, any other `## <motion name>` section
    the notes of that motion."""
    notes, bench, key, lines = {}, None, None, []

    def flush():
        nonlocal bench
        if key == "benchmark":
            bench = "\n".join(lines).strip()
        elif key is not None:
            notes[key] = "\n".join(lines).strip()

    for line in path.read_text().splitlines():
        if line.startswith("## "):
            flush()
            key, lines = line[3:].strip(), []
        else:
            lines.append(line)
    flush()
    return {"notes": notes, "benchmark": bench}


def motion_floors(motion: dict) -> dict:
    """The physical floor of the user force at a motion's lift-off (statics.py), with each
    foot's CoP on its sole's edge and with the CoP margin the motion keeps (report.py)."""
    user = motion["user"]
    settings = Settings(
        urdf=ROOT / motion["urdf"]["file"], user_name=user["name"], user_mass=user["mass_kg"],
        user_height=user["height_m"], chair_height=motion["chair_height_m"],
    )
    margin = max(0.0, round(report.foot_cop_margin(motion), 3))
    h = motion["chair_height_m"]
    return {
        "physical": statics.Statics(settings).solve(h),
        "margin": statics.Statics(settings, margin).solve(h),
        "margin_m": margin,
    }


def write_report(args) -> int:
    """REPORT.md with the notes and each motion's domain-duration bounds (motions.py)."""
    try:
        extra = read_notes(args.notes) if args.notes.exists() else {}
        extra["durations_bounds"] = {
            spec.name: {d.name: list(d.duration) for d in spec.domains} for spec in (build() for build in motions.MOTIONS.values())
        }
        extra["floors"] = motion_floors
        if args.library is not None:
            if not (args.library / library.INDEX).is_file():
                raise FileNotFoundError(f"{args.library / library.INDEX}: no library index")
            extra["library"] = lambda plots, out: library_report.section(args.library, plots, out)
        print(report.write_report(args.motions, args.out, extra))
    except (FileNotFoundError, exo.MotionError) as err:
        print(f"report: {err}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
