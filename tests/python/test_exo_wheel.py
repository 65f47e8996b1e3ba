"""The installed `exo` wheel: simulate() against the `exo-sim stand` CLI, Controller.step over the
nominal replay against u*, the Python exceptions of bad arguments, parallel simulations in a
thread pool, the shipped data and stubs, and examples/analyse_run.py.

The CLI is the binary named by the environment variable EXO_SIM_BIN (scripts/test: the one its
Rust build made), else `cargo run -p exo-sim` from the repository.
"""

import ast
import inspect
import json
import os
import subprocess
import sys
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import numpy as np
import pytest

import exo

ROOT = Path(__file__).resolve().parents[2]
# Short runs keep the cost low; 0.6 s covers the sitting domain's first third.
SHORT_S = 0.6


def exo_sim_cli(args, out):
    """Runs `exo-sim stand ARGS --out OUT`; returns summary.json's content."""
    binary = os.environ.get("EXO_SIM_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-sim", "--"]
    proc = subprocess.run([*cmd, "stand", *args, "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    # 0: success, 3: the run failed the success rule (a short run always does).
    assert proc.returncode in (0, 3), proc.stderr
    return json.loads((out / "summary.json").read_text())


def test_simulate_summary_equals_the_cli_summary_json(tmp_path):
    kwargs = dict(user="user1", spasticity="right", user_force="0.5", duration=SHORT_S)
    cli = exo_sim_cli(
        ["--user", "user1", "--spasticity", "right", "--user-force", "0.5", "--duration", str(SHORT_S)], tmp_path
    )
    run = exo.simulate(**kwargs)
    assert run.summary == cli
    assert run.summary["spasticity"] == "right:15" and run.summary["user"] == "user1"
    # A number means what its string means.
    assert exo.simulate(**{**kwargs, "user_force": 0.5}).summary == cli


def test_the_disturbance_estimate_is_a_setting_and_answers_a_spastic_knee(tmp_path):
    # The CLI's --no-disturbance-estimate is the setting's False; with the estimate the spastic
    # knees' tracking error is far smaller (0.05 against 0.37 over the whole run).
    kwargs = dict(spasticity="both", duration=SHORT_S)
    off = exo.simulate(**kwargs, controller_settings={"disturbance_enabled": False})
    assert off.summary == exo_sim_cli(["--spasticity", "both", "--duration", str(SHORT_S), "--no-disturbance-estimate"], tmp_path)
    on = exo.simulate(**kwargs)
    assert on.summary["max_tracking_error"] < 0.5 * off.summary["max_tracking_error"]
    with pytest.raises(ValueError, match="disturbance_gain"):
        exo.simulate(**kwargs, controller_settings={"disturbance_gain": 2.0})


def test_time_series_are_the_run(tmp_path):
    run = exo.simulate(duration=SHORT_S)
    n = len(run)
    assert n == round(SHORT_S / 1e-3) == run.summary["qp"]["ticks"]
    shapes = {
        "t": (n,),
        "q": (n, 18),
        "qdot": (n, 18),
        "qddot": (n, 18),
        "u": (n, 12),
        "u_applied": (n, 12),
        "zeta_expected": (n, 3),
        "zeta_applied": (n, 3),
        "gamma": (n, 15),
        "zmp": (n, 2),
        "com": (n, 3),
        "y": (n, 6),
        "tracking_error": (n,),
        "domain": (n,),
        "phase": (n,),
        "contacts": (n,),
        "status": (n,),
        "fallback": (n,),
        "fault": (n,),
    }
    for name, shape in shapes.items():
        assert getattr(run, name).shape == shape, name
    assert np.allclose(np.diff(run.t), 1e-3)
    assert set(run.phase) == {"sitting"} and set(run.contacts) == {"sitting"}
    assert (run.domain == 0).all() and (run.status == "solved").all() and (run.fallback == "none").all()
    assert run.tracking_error.max() == pytest.approx(run.summary["max_tracking_error"], rel=1e-12)
    pitch = np.degrees(run.qddot[:, 4])
    assert pitch.max() == pytest.approx(run.summary["max_pitch_acc_deg_s2"], rel=1e-12)
    # The motion's URDF and the plant's are the shipped ones unless root= says otherwise.
    assert run.plant_urdf.startswith(exo.data_root())
    # write() makes the CLI's files.
    files = {Path(f).name for f in run.write(tmp_path / "out")}
    assert {"summary.json", "report.md", "run.mcap"} <= files and any(f.endswith(".png") for f in files)
    assert json.loads((tmp_path / "out" / "summary.json").read_text()) == run.summary


def test_root_and_motion_file_override_the_shipped_data():
    base = exo.simulate(duration=0.05).summary
    # The committed nominal motion is the library's nominal 0.60 m cell: pinned, the same run.
    repo = exo.simulate(duration=0.05, root=ROOT, motion_file=ROOT / "trajectories" / "chair_to_stand.mcap")
    assert repo.summary["plan"] is None and base["plan"]["cells"][0]["file"].endswith("nominal_600mm.mcap")
    assert {**repo.summary, "plan": base["plan"]} == base
    assert repo.plant_urdf.startswith(str(ROOT))
    urdf = exo.simulate(duration=0.05, user=ROOT / "assets" / "urdf" / "exo_nominal.urdf", controller_user="nominal").summary
    assert {**urdf, "user": "nominal"} == base


def test_the_library_serves_the_chair_the_controller_estimates():
    mid = exo.simulate(chair_height=0.625, duration=0.05).summary["plan"]
    assert [c["chair_height_m"] for c in mid["cells"]] == [0.6, 0.65]
    assert abs(mid["chair_height_estimate_error_m"]) < 1e-9
    mismatch = exo.simulate(user="user1", controller_user="nominal", duration=0.05).summary["plan"]
    assert mismatch["controller_user"] == "nominal" and mismatch["seat_cells"][0]["file"].endswith("user1_600mm.mcap")
    assert exo.simulate(user="user1", duration=0.05).summary["plan"]["controller_user"] == "user1"
    with pytest.raises(exo.SimulationError, match="outside the library"):
        exo.simulate(chair_height=0.9, duration=0.05)
    with pytest.raises(ValueError, match="controller-user"):
        exo.simulate(controller_user="user9", duration=0.05)
    with pytest.raises(exo.SimulationError, match="controller-user or --motion-file"):
        exo.simulate(user=ROOT / "assets" / "urdf" / "exo_nominal.urdf", duration=0.05)
    data = Path(exo.data_root())
    index = json.loads((data / "trajectories/library/index.json").read_text())
    solved = [c for c in index["cells"] if c["status"] == "solved"]
    assert all((data / "trajectories/library" / c["file"]).read_bytes() == (ROOT / "trajectories/library" / c["file"]).read_bytes() for c in solved)


def sensors(k, wrench, sitting):
    """The sensors of a knot as crates/exo-control/tests/controller.rs builds them."""
    feet = np.array([[wrench[2] / 4] * 4, [wrench[8] / 4] * 4])
    return feet, (wrench[14] if sitting else 0.0)


@pytest.mark.parametrize("name", ["chair-to-stand", "chair-to-crouch-to-stand"])
def test_controller_replays_the_nominal_motion(name):
    motion = exo.Motion.nominal(name)
    # As the Rust replay: knots are not a closed loop (a knot's state and wrenches do not follow
    # from the last command), which the disturbance estimate would read as a torque.
    ctrl = exo.Controller(exo.Model.nominal(), motion, disturbance_enabled=False)
    phases, worst = [], 0.0
    for i, d in enumerate(motion.domains):
        sitting = len(d.contacts) == 3
        # A domain's first knot repeats the previous one's last; it is fed once.
        for k in range(1 if i > 0 else 0, d.num_knots):
            feet, seat = sensors(k, d.wrench[k], sitting)
            cmd = ctrl.step(d.q[k], d.qdot[k], feet, d.t[k], seat_force=seat)
            assert cmd["fallback"] == "none" and cmd["fault"] is None, (name, d.t[k], cmd)
            assert cmd["status"] in ("solved", "almost_solved")
            if not phases or phases[-1] != cmd["phase"]:
                phases.append(cmd["phase"])
            if cmd["phase"] != "stopping":
                assert abs(cmd["domain"] - i) <= 1
                u_star = d.u[k]
                worst = max(worst, np.abs(cmd["u"] - u_star).max() / max(1.0, np.abs(u_star).max()))
    assert phases == ["sitting", "stand1", "stand2", "stopping"]
    # The Rust replay's tolerance (crates/exo-control/tests/controller.rs).
    assert worst < 1e-3, worst


def test_motion_content_as_arrays():
    m = exo.Motion.nominal()
    assert m.domain_names == ["sitting", "standing"] and m.duration == pytest.approx(3.5)
    assert m.meta["q_names"] == exo.JOINT_ORDER
    sitting = m.domain("sitting")
    assert sitting.contacts == ["right_foot", "left_foot", "chair"] and sitting.guard == "chair_fz_zero"
    k = sitting.num_knots
    assert sitting.q.shape == (k, 18) and sitting.u.shape == (k, 12) and sitting.wrench.shape == (k, 15)
    ny = len(sitting.outputs)
    assert sitting.H0.shape == (ny, 18)
    assert sitting.bezier_coefficients.shape == (ny, sitting.bezier_degree + 1)
    # h0 at the knots follows the Bezier fit to its stated error.
    for j in range(k):
        h_d, _, _ = sitting.desired_outputs(sitting.t[j])
        assert np.all(np.abs(sitting.h0(sitting.q[j]) - h_d) <= sitting.bezier_fit_error + 1e-12)
    polygon = m.meta["support_polygons"]["sp_feet"]
    assert polygon.ndim == 2 and polygon.shape[1] == 2
    with pytest.raises(KeyError):
        m.domain("flying")


def test_a_motion_loads_from_its_bytes_as_from_its_file():
    path = ROOT / "trajectories" / "chair_to_stand.mcap"
    m, b = exo.Motion.load(path), exo.Motion.from_bytes(path.read_bytes(), "in-memory.mcap")
    assert b.file == "in-memory.mcap" and b.domain_names == m.domain_names
    for d, e in zip(m.domains, b.domains):
        np.testing.assert_array_equal(d.q, e.q)
        np.testing.assert_array_equal(d.wrench, e.wrench)
    with pytest.raises(exo.MotionError, match=r"^in-memory\.mcap: truncated MCAP file"):
        exo.Motion.from_bytes(path.read_bytes()[:1000], "in-memory.mcap")
    with pytest.raises(exo.MotionError, match=r"^\(bytes\): not an MCAP file"):
        exo.Motion.from_bytes(b"not an mcap file")


def test_motion_bounds_are_the_shipped_limits_by_default(tmp_path):
    m, mass = exo.Motion.nominal(), exo.Model.nominal().mass
    shipped = m.bounds(mass)
    assert [b["name"] for b in shipped] == [b["name"] for b in m.bounds(mass, ROOT / "assets" / "urdf" / "limits.json")]
    torque = [b for b in shipped if b["name"] == "torque l_knee"]
    assert [b["side"] for b in torque] == ["lower", "upper"] and torque[1]["limit"] == 219.0
    knots = sum(d.num_knots for d in m.domains)
    assert torque[1]["unit"] == "N m" and len(torque[1]["labels"]) == len(torque[1]["values"]) == knots
    cone = next(b for b in shipped if b["name"] == "chair friction F_x" and b["side"] == "upper")
    assert cone["limit"] is None and cone["limit_text"] == "0.5 F_z / sqrt(2)"
    with pytest.raises(FileNotFoundError):
        m.bounds(mass, tmp_path / "missing.json")
    (tmp_path / "bad.json").write_text("{}")
    with pytest.raises(ValueError, match="joints.l_hip_frontal.opt_lower_rad is not a number"):
        m.bounds(mass, tmp_path / "bad.json")


def test_bad_arguments_raise_the_right_exceptions(tmp_path):
    for kwargs, message in [
        (dict(motion="chair"), "--motion"),
        (dict(user="user9"), "--user"),
        (dict(user_force="-1"), "--user-force"),
        (dict(user_force=-1.0), "--user-force"),
        (dict(spasticity="middle"), "--spasticity"),
        (dict(torque_deficiency="r_elbow"), "--torque-deficiency"),
        (dict(torque_deficiency="right:2"), "--torque-deficiency"),
        (dict(chair_height=5.0), "--chair-height"),
        (dict(chair_height=float("nan")), "--chair-height"),
        (dict(duration=0.0), "--duration"),
        (dict(controller_settings={"alpha": -1.0}), "alpha"),
    ]:
        with pytest.raises(ValueError, match=message):
            exo.simulate(**kwargs)
    with pytest.raises(TypeError, match="bogus"):
        exo.simulate(controller_settings={"bogus": 1.0})
    with pytest.raises(TypeError):
        exo.simulate(user_force=[1.0])
    for kwargs in [
        dict(motion_file=tmp_path / "missing.mcap"),
        dict(user=str(tmp_path / "missing.urdf")),
        dict(root=tmp_path / "no-such-dir"),
    ]:
        with pytest.raises(FileNotFoundError):
            exo.simulate(duration=0.01, **kwargs)
    with pytest.raises(FileNotFoundError):
        exo.Motion.load(tmp_path / "missing.mcap")
    (tmp_path / "bad.mcap").write_bytes(b"not an mcap file")
    with pytest.raises(exo.MotionError, match="not an MCAP file"):
        exo.Motion.load(tmp_path / "bad.mcap")
    with pytest.raises(exo.MotionError):
        exo.simulate(motion_file=tmp_path / "bad.mcap")
    with pytest.raises(ValueError):
        exo.Motion.nominal("chair-to-sky")
    with pytest.raises(exo.SimulationError, match="outside the library"):
        exo.simulate(chair_height=1.1, duration=0.01)
    with pytest.raises(exo.SimulationError, match="seated pose"):
        exo.simulate(chair_height=1.1, duration=0.01, motion_file=ROOT / "trajectories" / "chair_to_stand.mcap")

    motion, model = exo.Motion.nominal(), exo.Model.nominal()
    with pytest.raises(TypeError, match="nope"):
        exo.Controller(model, motion, nope=1)
    with pytest.raises(ValueError, match="kp"):
        exo.Controller(model, motion, kp=-1.0)
    with pytest.raises(ValueError, match="stop_phase"):
        exo.Controller(model, motion, stop_phase=2.0)
    with pytest.raises(ValueError):
        exo.Controller(exo.Model.from_urdf(ROOT / "assets" / "urdf" / "exo_nominal.urdf", floating_base=False), motion)
    ctrl = exo.Controller(model, motion)
    d = motion.domains[0]
    feet, seat = sensors(0, d.wrench[0], True)
    good = ctrl.step(d.q[0], d.qdot[0], feet, d.t[0], seat)
    with pytest.raises(ValueError, match="shape"):
        ctrl.step(d.q[0][:17], d.qdot[0], feet, d.t[0])
    with pytest.raises(ValueError, match="foot_forces"):
        ctrl.step(d.q[0], d.qdot[0], [1.0, 2.0, 3.0], d.t[0])
    q = d.q[1].copy()
    q[9] = np.nan
    with pytest.raises(ValueError, match="NaN"):
        ctrl.step(q, d.qdot[1], feet, d.t[1])
    assert ctrl.command["fallback"] == "hold" and "NaN" in ctrl.command["fault"]
    q[9] = 7.0  # a knee far outside its limits: a sensor fault
    with pytest.raises(ValueError, match="out of range"):
        ctrl.step(q, d.qdot[1], feet, d.t[1])
    safe = ctrl.command
    assert safe["fallback"] == "hold" and "out of range" in safe["fault"]
    assert np.array_equal(safe["u"], good["u"])
    # ... and the controller recovers on good sensors (as a flat (8,) foot_forces).
    again = ctrl.step(d.q[1], d.qdot[1], feet.ravel(), d.t[1], seat)
    assert again["fault"] is None and again["fallback"] == "none"
    for cls in (exo.DynamicsError, exo.MotionError, exo.ControlError, exo.SimulationError):
        assert issubclass(cls, exo.ExoError) and not issubclass(cls, ValueError)


def test_simulations_run_in_parallel_in_a_thread_pool():
    cases = [dict(duration=SHORT_S), dict(duration=SHORT_S, spasticity="right", user="user1")]
    sequential = [exo.simulate(**c).summary for c in cases]
    with ThreadPoolExecutor(max_workers=2) as pool:
        parallel = [r.summary for r in pool.map(lambda c: exo.simulate(**c), cases)]
    assert parallel == sequential
    # The GIL is released while a run computes: this thread keeps running meanwhile.
    started = threading.Event()

    def work():
        started.set()
        return exo.simulate(duration=SHORT_S)

    with ThreadPoolExecutor(max_workers=1) as pool:
        future = pool.submit(work)
        started.wait()
        spins = 0
        while not future.done():
            spins += 1
        future.result()
    assert spins > 10_000, spins


def test_the_wheel_is_installed_with_its_data_and_stubs(tmp_path):
    package = Path(exo.__file__).parent
    assert "site-packages" in package.parts, f"exo should be the installed wheel, not {package}"
    assert (package / "__init__.pyi").exists() and (package / "py.typed").exists()
    data = Path(exo.data_root())
    for rel in ("assets/urdf/exo_nominal.urdf", "assets/urdf/limits.json", "trajectories/chair_to_stand.mcap"):
        assert (data / rel).read_bytes() == (ROOT / rel).read_bytes()
    # Outside the repository, in a fresh interpreter.
    code = "import exo; r = exo.simulate(duration=0.02); print(r.summary['qp']['ticks'])"
    out = subprocess.run([sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "20"
    for name in ("simulate", "Controller", "Motion", "Domain", "SimulationResult", "Model", "data_root"):
        assert len(getattr(exo, name).__doc__ or "") > 80, name
    assert "chair_height" in exo.simulate.__doc__ and "foot_forces" in exo.Controller.step.__doc__


def test_the_stubs_cover_every_public_name():
    tree = ast.parse((Path(exo.__file__).parent / "__init__.pyi").read_text())
    stubbed = {}
    for node in tree.body:
        if isinstance(node, ast.ClassDef):
            stubbed[node.name] = {n.name for n in node.body if isinstance(n, ast.FunctionDef)}
        elif isinstance(node, ast.FunctionDef):
            stubbed[node.name] = set()
        elif isinstance(node, ast.AnnAssign):
            stubbed[node.target.id] = set()
    for name in (n for n in dir(exo) if not n.startswith("_")):
        obj = getattr(exo, name)
        if inspect.ismodule(obj):
            continue  # the compiled extension itself, exo.exo
        assert name in stubbed, name
        if isinstance(obj, type) and not issubclass(obj, BaseException):
            public = {a for a in vars(obj) if not a.startswith("_")}
            assert public <= stubbed[name], (name, public - stubbed[name])
            for attr in public:
                assert getattr(obj, attr).__doc__, f"{name}.{attr} has no docstring"


def test_the_example_writes_its_plots(tmp_path):
    out = tmp_path / "plots"
    proc = subprocess.run(
        [sys.executable, str(ROOT / "examples" / "analyse_run.py"), str(out), "--user", "user1", "--duration", "1.0"],
        capture_output=True,
        text=True,
    )
    assert proc.returncode == 0, proc.stderr
    for name in ("tracking_error.png", "pitch_acceleration.png", "contact_forces.png"):
        png = out / name
        assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n", name
        assert png.stat().st_size > 10_000, name


def test_robustness_returns_the_study_json(tmp_path):
    # The reduced study of one motion (a few cases per table, ~10 runs, GIL released).
    # One worst case animated (each is a full-fidelity re-run; the CLI's default is three).
    study = exo.robustness(["chair-to-stand"], reduced=True, out=tmp_path, worst=1)
    assert study["study"]["selection"] == "reduced"
    assert study["study"]["motions"] == ["chair-to-stand"]
    assert {"runs", "ranges", "baseline", "stability", "conclusions"} <= set(study)
    user1 = study["runs"]["users"]["chair-to-stand"]["user1"]
    assert user1["user"] == "user1" and isinstance(user1["success"], bool)
    assert len(study["stability"]["chair-to-stand"]["eigenvalues"]) == 12
    # The files of `exo-sim robustness --out`, the JSON the same document.
    assert (tmp_path / "REPORT.md").is_file()
    assert json.loads((tmp_path / "robustness.json").read_text()) == study
    # The worst failed case's animation, shown in the report.
    failed = sum(not c["success"] for t in study["runs"].values() for m in t.values() for c in m.values())
    gifs = sorted(p.name for p in tmp_path.glob("worst_*.gif"))
    assert failed > 0 and len(gifs) == 1 and gifs[0].startswith("worst_1_")
    report = (tmp_path / "REPORT.md").read_text()
    assert all(f"]({g})" in report for g in gifs)


@pytest.mark.parametrize("motions", [["stand-to-chair"], []])
def test_robustness_bad_motions_raise_value_error(motions):
    with pytest.raises(ValueError):
        exo.robustness(motions, reduced=True)


def test_faults_run_as_the_cli_options_and_repeat():
    faults = {"encoders": "131072:200", "imu_noise": "0.05:0.2", "latency": 1, "foot_fault": "right:dropout@0.1+0.01"}
    a = exo.simulate(duration=0.2, faults={**faults, "seed": 5}).summary
    assert a == exo.simulate(duration=0.2, faults={**faults, "seed": 5}).summary
    assert a["faults"] == ["encoders:131072:200", "imu-noise:0.05:0.2", "latency:1", "foot:right:dropout@0.1+0.01"]
    # The dropout's 10 frames reach the controller one tick late, each refused.
    assert a["qp"]["sensor_faults"] == 10 and a["first_fault"].startswith("at t = 0.101 s")
    with pytest.raises(ValueError, match="--foot-fault"):
        exo.simulate(duration=0.05, faults={"foot_fault": "middle:stuck"})
    with pytest.raises(ValueError, match="unknown key"):
        exo.simulate(duration=0.05, faults={"gremlins": 1})


def test_the_watchdog_refuses_a_stale_frame():
    motion = exo.Motion.nominal()
    ctrl = exo.Controller(exo.Model.nominal(), motion)
    d = motion.domain("sitting")
    feet, seat = sensors(3, d.wrench[3], True)
    t = d.t[3]
    assert ctrl.step(d.q[3], d.qdot[3], feet, t, seat_force=seat)["fault"] is None
    with pytest.raises(ValueError, match="stale"):
        ctrl.step(d.q[3], d.qdot[3], feet, t + 0.004, seat_force=seat, stamp=t)
    assert ctrl.command["fallback"] == "hold" and "stale" in ctrl.command["fault"]
    assert exo.Controller.default_settings()["watchdog_max_age_s"] == pytest.approx(2.5e-3)


def test_the_rapier_plant_runs_from_python():
    s = exo.simulate(duration=0.1, plant="rapier").summary
    assert s["plant"] == "rapier" and len(s["slip"]["distance_m"]) == 3
    assert exo.simulate(duration=0.1).summary["slip"] is None
    with pytest.raises(ValueError, match="ideal or rapier"):
        exo.simulate(duration=0.05, plant="mujoco")


def test_export_image_writes_the_clis_image(tmp_path):
    # exo.export_image is exo-sim export-image: the same bytes, the same sizes.
    motion = ROOT / "trajectories" / "chair_to_stand.mcap"
    sizes = exo.export_image(str(motion), str(tmp_path / "py.img"), root=str(ROOT))
    binary = os.environ.get("EXO_SIM_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-sim", "--"]
    out = tmp_path / "cli.img"
    proc = subprocess.run([*cmd, "export-image", "--motion", str(motion), "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "py.img").read_bytes() == out.read_bytes()
    assert sizes == json.loads(proc.stdout)
    assert sizes["bytes"] == out.stat().st_size and sizes["domains"] == 2
    assert (tmp_path / "py.img").read_bytes()[:8] == b"EXOIMAGE"
    with pytest.raises(FileNotFoundError, match="no_such.mcap"):
        exo.export_image(str(tmp_path / "no_such.mcap"), str(tmp_path / "x.img"))


def assert_table_holds_the_journal(out):
    """runs.parquet, read as is by polars and by pandas, holds the journal's rows value for value
    (null where a run lacks a metric)."""
    import pandas as pd
    import polars as pl

    _, *lines = (out / "runs.jsonl").read_text().splitlines()
    rows = sorted((json.loads(line) for line in lines), key=lambda r: r["case"]["index"])
    want = []
    for r in rows:
        row = {**r["case"], "outcome": r["outcome"], "detail": r["detail"]}
        # A metric named as a case column is `summary.NAME` (the summary's chair_height_m, plant).
        row.update({(f"summary.{k}" if k in row else k): v for k, v in r["metrics"].items()})
        want.append(row)
    table = pl.read_parquet(out / "runs.parquet")
    assert table.height == len(rows) and table.columns[:2] == ["index", "seed"]
    assert table.schema["seed"] == pl.UInt64 and table.schema["user_mass_kg"] == pl.Float64
    assert table.schema["outcome"] == pl.String
    for got, row in zip(table.to_dicts(), want):
        for name, value in got.items():
            assert value == row.get(name), (row["index"], name, value, row.get(name))
        assert set(row) <= set(got)
    frame = pd.read_parquet(out / "runs.parquet")
    assert list(frame.columns) == table.columns and len(frame) == len(rows)
    for i, row in enumerate(want):
        for name in table.columns:
            value, expected = frame[name].iloc[i], row.get(name)
            assert (pd.isna(value) if expected is None else value == expected), (i, name, value, expected)


def test_campaign_writes_the_clis_rows(tmp_path):
    # exo.campaign is exo-sim campaign: the same rows for the same config and seed.
    summary = exo.campaign(str(tmp_path / "py"), runs=2, seed=9, jobs=2, root=str(ROOT))
    assert summary["runs"] == 2 and sum(summary["outcomes"].values()) == 2
    low, high = summary["success_wilson95"]
    assert 0.0 <= low <= summary["success_rate"] <= high <= 1.0
    binary = os.environ.get("EXO_SIM_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-sim", "--"]
    out = tmp_path / "cli"
    proc = subprocess.run([*cmd, "campaign", "--runs", "2", "--seed", "9", "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    rows = lambda d: (d / "runs.jsonl").read_text().splitlines()
    assert rows(tmp_path / "py") == rows(out)
    report = (tmp_path / "py" / "REPORT.md").read_text()
    assert report.startswith("# Campaign: 2 runs, seed 9")
    for png in ("success_map.png", "failure_modes.png"):
        assert f"]({png})" in report and (tmp_path / "py" / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert (tmp_path / "py" / "runs.parquet").read_bytes() == (out / "runs.parquet").read_bytes()
    assert_table_holds_the_journal(tmp_path / "py")
    bad = tmp_path / "bad.toml"
    bad.write_text('[chair_height_m]\ndist = "uniform"\nmin = 0.7\nmax = 0.5\n')
    with pytest.raises(ValueError, match="chair_height_m.max"):
        exo.campaign(str(tmp_path / "bad"), config=str(bad), runs=1)
