"""The twin from Python: the same episode as armscye-dress (state hash), scenarios from files
and dicts, bad keys as InputError, stepping, reading the scene, rendering, and episodes in
threads (the GIL is released while C++ runs)."""

import json
import subprocess
import threading

import numpy as np
import pytest

import armscye
from conftest import dress_binary, short_scenario


def test_default_episode_matches_armscye_dress(tmp_path, source_dir):
    path = f"{source_dir}/assets/scenarios/default.yaml"
    result = armscye.Episode(armscye.scenario(path)).run()
    dress = dress_binary()
    if dress is None:
        pytest.skip("ARMSCYE_DRESS (the armscye-dress binary) not given")
    subprocess.run([dress, "--scenario", path, "--out", str(tmp_path), "--render", "none",
                    "--no-geometry", "--quiet"], check=True, capture_output=True)
    expected = json.loads((tmp_path / "results.json").read_text())
    assert result.state_hash_text == expected["state_hash"]
    assert result.label == expected["label"]
    assert len(result.events) == len(expected["events"])
    # the same scenario given as a dict of its keys is the same episode
    from_dict = armscye.Episode(armscye.scenario(armscye.default_scenario_dict())).run()
    assert from_dict.state_hash == result.state_hash


def test_results_and_time_series():
    e = armscye.Episode(armscye.scenario(short_scenario(1.0)))
    r = e.run()
    assert e.done and r.label == "timeout"
    ts = r.timeseries()
    n = len(ts["t"])
    assert n >= 100 and ts["W_p_gripper"].shape == (n, 3)
    assert np.all(np.diff(ts["t"]) >= 0)  # the closing sample may repeat the last instant
    assert r.metrics["peak_pull_N"] == pytest.approx(ts["pull"].max())
    doc = e.results_json()
    assert doc["label"] == "timeout" and doc["state_hash"] == r.state_hash_text
    assert r.events[-1]["type"] == "end"


def test_step_tick_by_tick_and_read_the_scene():
    sc = armscye.scenario(short_scenario(0.5))
    e = armscye.Episode(sc)
    nodes0 = e.cloth_nodes()
    assert nodes0.shape == (1000, 3) or nodes0.shape[1] == 3 and len(nodes0) > 100
    assert e.step(10)
    assert e.time == pytest.approx(10 * sc.dt)
    truth = e.ground_truth()
    assert armscye.elbow_angle(truth) == pytest.approx(e.elbow_angle())
    est = e.estimate()
    assert np.linalg.norm(est.p_e - truth.p_e) < 0.05
    s_D = e.state_D()
    assert s_D.q.shape == (7,) and np.isfinite(s_D.O_T_EE).all()
    while e.step(100):
        pass
    assert e.label == "timeout"
    assert not np.allclose(e.cloth_nodes(), nodes0)
    assert e.state_hash() == e.result.state_hash


def test_render_is_an_rgb_image():
    e = armscye.Episode(armscye.scenario(short_scenario(0.2)))
    img = e.render("front", 160, 90)
    assert img.shape == (90, 160, 3) and img.dtype == np.uint8
    assert img.std() > 5  # not a blank frame
    with pytest.raises(ValueError):
        e.render("nowhere", 160, 90)


def test_bad_scenarios_are_input_errors_naming_the_key(tmp_path, source_dir):
    keys = short_scenario(1.0)
    keys["garment"] = {"preset": "long_rigid_sleeve", "nodez": 10}
    with pytest.raises(armscye.InputError, match="nodez") as info:
        armscye.scenario(keys)
    assert isinstance(info.value, ValueError) and "<dict>" in str(info.value)
    with pytest.raises(ValueError, match="finite"):
        armscye.scenario({**short_scenario(1.0), "seed": float("nan")})
    bad = tmp_path / "bad.yaml"
    bad.write_text(f"format_version: 1\npolicy: {{type: dressing-coordinate, file: "
                   f"{source_dir}/assets/policies/dressing_coordinate.json}}\n"
                   "limits: {duration_s: -1}\n")
    with pytest.raises(armscye.InputError, match="bad.yaml:3:.*duration_s"):
        armscye.scenario(str(bad))
    with pytest.raises(armscye.InputError, match="missing.json"):
        armscye.Episode(armscye.scenario({**short_scenario(1.0),
                                          "policy": {"type": "dressing-coordinate",
                                                     "file": "missing.json"}}))


def test_episodes_in_threads_match_sequential_runs():
    scs = [armscye.scenario({**short_scenario(0.6), "seed": s}) for s in (1, 2)]
    sequential = [armscye.Episode(sc).run().state_hash for sc in scs]
    out = [None, None]

    def run(i):
        out[i] = armscye.Episode(scs[i]).run().state_hash

    threads = [threading.Thread(target=run, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert out == sequential
