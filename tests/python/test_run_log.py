"""The run log's scene (crates/exo-sim/src/outputs/run_log.rs): every `/scene` message of a
run's run.mcap is a `foxglove.SceneUpdate` by Foxglove's published JSON schema (vendored in
crates/exo-sim/tests/data/foxglove/), and the schema does refuse a broken entity. The Rust
tests (crates/exo-sim/tests/run_log.rs) check the rest of the log: channels, rates, frames."""

import copy
import json
from pathlib import Path

import jsonschema
from mcap.reader import make_reader

import exo

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "crates" / "exo-sim" / "tests" / "data" / "foxglove" / "SceneUpdate.json"


def scenes(tmp_path):
    """The `/scene` messages of a 0.3 s nominal run's run.mcap, decoded."""
    exo.simulate(duration=0.3).write(tmp_path / "out")
    with open(tmp_path / "out" / "run.mcap", "rb") as f:
        return [json.loads(m.data) for _, _, m in make_reader(f).iter_messages(topics=["/scene"])]


def test_every_scene_message_is_a_foxglove_scene_update(tmp_path):
    schema = json.loads(SCHEMA.read_text())
    assert schema["title"] == "foxglove.SceneUpdate"
    validator = jsonschema.validators.validator_for(schema)(schema)
    validator.check_schema(schema)
    messages = scenes(tmp_path)
    assert messages
    for k, scene in enumerate(messages):
        errors = [f"{e.message} at {list(e.absolute_path)}" for e in validator.iter_errors(scene)]
        assert not errors, f"scene {k}: {errors}"
    # The schema does refuse: an entity without its frame, an arrow without its colour.
    bad = copy.deepcopy(messages[0])
    del bad["entities"][0]["frame_id"]
    assert not validator.is_valid(bad)
    bad = copy.deepcopy(messages[0])
    del bad["entities"][3]["arrows"][0]["color"]
    assert not validator.is_valid(bad)
