"""`python -m exo_traj`: bad input exits 1 with a message naming it, before any solve."""

import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "trajectories"))
from exo_traj import __main__ as cli  # noqa: E402


@pytest.mark.parametrize(
    "args, message",
    [
        (["--user", "nobody"], "unknown user 'nobody'"),
        (["--chair-height", "-0.2"], "--chair-height -0.2 m"),
        (["--knots", "11,26,31"], "has 2 domains, --knots gives 3"),
    ],
)
def test_bad_optimise_input(tmp_path, capsys, args, message):
    out = tmp_path / "m.mcap"
    assert cli.main(["optimise", "chair-to-stand", "--out", str(out), *args]) == 1
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_bad_knots_and_motion_are_usage_errors(tmp_path):
    for args in (["optimise", "chair-to-stand", "--knots", "11,x"], ["optimise", "stand-to-chair"]):
        with pytest.raises(SystemExit) as err:
            cli.main([*args, "--out", str(tmp_path / "m.mcap")])
        assert err.value.code == 2


def test_users_are_table_1():
    users = cli._users()
    assert {k: v[1:] for k, v in users.items()} == {
        "user1": (54.0, 1.62),
        "user2": (68.0, 1.80),
        "nominal": (73.0, 1.73),
        "user3": (90.0, 1.80),
    }
    assert all(path.exists() for path, _, _ in users.values())


def test_notes_sections(tmp_path):
    notes = tmp_path / "notes.md"
    notes.write_text("preamble\n## benchmark\nfast\n## chair_to_stand\n- a\n- b\n")
    assert cli.read_notes(notes) == {"notes": {"chair_to_stand": "- a\n- b"}, "benchmark": "fast"}
