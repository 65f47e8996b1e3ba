"""The two generators of the exo + user models agree: `assets/generate.py` (Python) and the
`exo-model` binary (crates/exo-model, Rust) read the same `assets/model_parameters.json`.

For seeded random users of the campaign's range (50-90 kg, 1.55-1.90 m) and the two named in
issue 20, both write the URDF of a sampled user; the texts must agree under generate.py's own
rule for another CPU (`text_differences`: the text identical, numbers within NUMBER_RTOL; on
this machine they are byte-identical), and Pinocchio must read the same model from both (mass
matrix to 1e-12 for one text), whose mass is the user's plus the exo's 74.4 kg.

The binary is the one named by EXO_MODEL_BIN (scripts/test: target/debug/exo-model, built by
its `cargo test --no-run`), else `cargo run -p exo-model`.
"""

from __future__ import annotations

import importlib.util
import os
import pathlib
import random
import subprocess
import sys

import numpy as np
import pinocchio as pin
import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]
EXO_MASS = 74.4


def _generator():
    spec = importlib.util.spec_from_file_location("generate", REPO / "assets" / "generate.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


GEN = _generator()


def _users():
    rng = random.Random(20)
    sampled = [(round(rng.uniform(50.0, 90.0), 3), round(rng.uniform(1.55, 1.90), 4)) for _ in range(4)]
    return [(62.0, 1.58), (88.0, 1.88)] + sampled


def exo_model_urdf(mass, height):
    """`exo-model urdf --mass MASS --height HEIGHT`'s stdout."""
    binary = os.environ.get("EXO_MODEL_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-model", "--"]
    proc = subprocess.run([*cmd, "urdf", "--mass", repr(mass), "--height", repr(height)], cwd=REPO,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def pinocchio_model(text):
    root = pin.JointModelComposite()
    for j in (pin.JointModelPX(), pin.JointModelPY(), pin.JointModelPZ(),
              pin.JointModelRZ(), pin.JointModelRY(), pin.JointModelRX()):
        root.addJoint(j)
    return pin.buildModelFromXML(text, root)


@pytest.mark.parametrize("mass,height", _users())
def test_both_generators_write_the_same_model(mass, height):
    rust = exo_model_urdf(mass, height)
    python = GEN.urdf_text(*GEN.SAMPLED_USER, mass, height)
    assert GEN.text_differences(python, rust) == []
    models = [pinocchio_model(t) for t in (python, rust)]
    for m in models:
        assert abs(pin.computeTotalMass(m) - (mass + EXO_MASS)) < 1e-10
    q = np.random.default_rng(7).uniform(-0.4, 0.4, models[0].nq)
    d_python, d_rust = (pin.crba(m, m.createData(), q) for m in models)
    # One text (this machine: all of them so far) is one model; numbers a last digit apart
    # (another CPU's libm, within NUMBER_RTOL = 1e-11) move D by about as much.
    rtol = 1e-12 if rust == python else 10 * GEN.NUMBER_RTOL
    assert np.max(np.abs(d_rust - d_python)) <= rtol * np.max(np.abs(d_python))


def test_the_committed_models_are_the_binarys():
    """The Table 1 users through the binary: the committed files, under the same rule."""
    binary = os.environ.get("EXO_MODEL_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-model", "--"]
    for stem, *_ in GEN.USERS:
        proc = subprocess.run([*cmd, "urdf", "--table", stem], cwd=REPO, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        committed = (REPO / "assets" / "urdf" / f"{stem}.urdf").read_text()
        assert GEN.text_differences(committed, proc.stdout) == [], stem


def test_both_refuse_an_implausible_user():
    binary = os.environ.get("EXO_MODEL_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-model", "--"]
    rust = subprocess.run([*cmd, "urdf", "--mass", "70", "--height", "3.0"], cwd=REPO,
                          capture_output=True, text=True)
    assert rust.returncode == 1 and "height_m" in rust.stderr
    python = subprocess.run([sys.executable, str(REPO / "assets" / "generate.py"), "--user", "70", "3.0"],
                            capture_output=True, text=True)
    assert python.returncode == 2 and "HEIGHT" in python.stderr


@pytest.mark.parametrize("mass,height", [(62.0, 1.58), (88.0, 1.88)])
def test_exo_dynamics_reads_the_rust_model_as_pinocchio_reads_the_python_one(mass, height, tmp_path):
    """The chain a campaign uses (the Rust generator, then exo-dynamics) against the
    independent one (generate.py, then Pinocchio): mass and mass matrix, to test_pinocchio's
    1e-9 of the largest entry."""
    import exo

    path = tmp_path / "sampled.urdf"
    path.write_text(exo_model_urdf(mass, height))
    ours = exo.Model.from_urdf(str(path), floating_base=True)
    ref = pinocchio_model(GEN.urdf_text(*GEN.SAMPLED_USER, mass, height))
    # Pinocchio's coordinates by name: the composite root is the six base coordinates.
    order = list(range(6)) + [ref.idx_vs[ref.getJointId(n)] for n in exo.JOINT_ORDER[6:]]
    q = np.random.default_rng(11).uniform(-0.4, 0.4, 18)
    q_pin = np.zeros(18)
    q_pin[order] = q
    d_ref = pin.crba(ref, ref.createData(), q_pin)
    d_ref = np.triu(d_ref) + np.triu(d_ref, 1).T
    d_ours = np.asarray(ours.crba(q))
    assert np.max(np.abs(d_ours - d_ref[np.ix_(order, order)])) <= 1e-9 * np.max(np.abs(d_ref))
    assert abs(ours.mass - (mass + EXO_MASS)) < 1e-10
