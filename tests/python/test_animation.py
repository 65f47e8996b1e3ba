"""The animations through the wheel: `SimulationResult.animate` writes the `animation.gif` of
`exo-sim stand` for the same run, byte for byte; `Motion.animate` the nominal knots at 25 frames a
second; both decode with the expected frames, delays and size, release the GIL, and name a bad
path."""

import math
import os
import subprocess
import threading
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from PIL import Image

import exo

ROOT = Path(__file__).resolve().parents[2]
# 0.6 s: 15 frames, enough to see the figure move, cheap to draw.
SHORT_S = 0.6


def decoded(path):
    """(size, frames, each frame's delay in ms) of the GIF at `path`."""
    with Image.open(path) as im:
        delays = []
        for k in range(im.n_frames):
            im.seek(k)
            delays.append(im.info["duration"])
        return im.size, im.n_frames, delays


def frames_over(t0, t1):
    """Frames of an animation from t0 to t1 at 25 a second (frame k at t0 + k / 25)."""
    return math.floor((t1 - t0) * 25 + 1e-9) + 1


def test_a_runs_animation_is_the_clis(tmp_path):
    run = exo.simulate(duration=SHORT_S)
    info = run.animate(tmp_path / "run.gif")
    t = run.t
    assert info["frames"] == frames_over(t[0], t[-1]) == round(SHORT_S * 25)
    assert info["fps"] == 25 and info["path"] == str(tmp_path / "run.gif")
    size, frames, delays = decoded(tmp_path / "run.gif")
    assert (size, frames) == ((info["width"], info["height"]), info["frames"])
    assert delays == [40] * frames
    binary = os.environ.get("EXO_SIM_BIN")
    cmd = [binary] if binary else ["cargo", "run", "--quiet", "-p", "exo-sim", "--"]
    out = tmp_path / "cli"
    proc = subprocess.run([*cmd, "stand", "--duration", str(SHORT_S), "--out", str(out)], cwd=ROOT, capture_output=True, text=True)
    assert proc.returncode in (0, 3), proc.stderr
    assert (out / "animation.gif").read_bytes() == (tmp_path / "run.gif").read_bytes()


@pytest.mark.parametrize("name", ["chair-to-stand", "chair-to-crouch-to-stand"])
def test_a_motions_knots_animate_from_its_first_knot_to_its_last(tmp_path, name):
    motion = exo.Motion.nominal(name)
    info = motion.animate(tmp_path / "motion.gif")
    first, last = motion.domains[0].t[0], motion.domains[-1].t[-1]
    assert info["frames"] == frames_over(first, last)
    assert abs(info["frames"] - motion.duration * 25) <= 1
    size, frames, delays = decoded(tmp_path / "motion.gif")
    assert (size, frames) == ((info["width"], info["height"]), info["frames"])
    assert delays == [40] * frames
    # The pictures fit the report's size limits (760 x 470 px, at least 640 wide).
    assert 640 <= size[0] <= 760 and size[1] <= 470


def test_drawing_releases_the_gil(tmp_path):
    motion = exo.Motion.nominal("chair-to-crouch-to-stand")
    started = threading.Event()

    def work():
        started.set()
        return motion.animate(tmp_path / "gil.gif")

    with ThreadPoolExecutor(max_workers=1) as pool:
        future = pool.submit(work)
        started.wait()
        spins = 0
        while not future.done():
            spins += 1
        future.result()
    assert spins > 1000, spins


def test_bad_paths_name_the_path(tmp_path):
    run = exo.simulate(duration=0.05)
    motion = exo.Motion.nominal()
    for animate in (run.animate, motion.animate):
        with pytest.raises(ValueError, match=r"out\.png.*\.gif"):
            animate(tmp_path / "out.png")
        with pytest.raises(FileNotFoundError, match="no_such_dir"):
            animate(tmp_path / "no_such_dir" / "a.gif")
        with pytest.raises(OSError):
            (tmp_path / "dir.gif").mkdir(exist_ok=True)
            animate(tmp_path / "dir.gif")
    with pytest.raises(FileNotFoundError, match="no_such_root"):
        motion.animate(tmp_path / "a.gif", root=tmp_path / "no_such_root")
    # A root without the motion's model: the missing URDF is named.
    with pytest.raises(FileNotFoundError, match="exo_nominal.urdf"):
        motion.animate(tmp_path / "a.gif", root=tmp_path)
