"""The twin from Python: the same episode as armscye-dress (state hash), scenarios from files
and dicts (the empty one the defaults; a scenario's dict from the key table loads back to
it), bad keys as InputError and a scene that cannot be built
as SetupError, the time series equal to timeseries.csv, stepping, reading the scene, rendering,
and episodes in threads (the GIL is released while C++ runs)."""

import csv
import json
import re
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
    assert result.state_hash == expected["state_hash"]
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
    n = len(ts["t_s"])
    assert n >= 100 and ts["gripper_x_m"].shape == (n,)
    assert np.all(np.diff(ts["t_s"]) >= 0)  # the closing sample may repeat the last instant
    assert r.metrics["peak_pull_N"] == pytest.approx(ts["pull_N"].max())
    # the safety metrics' peaks are their columns' maxima
    assert r.metrics["peak_wrist_force_N"] == pytest.approx(ts["wrist_force_N"].max())
    assert r.metrics["peak_shoulder_torque_Nm"] == pytest.approx(ts["shoulder_torque_Nm"].max())
    assert r.metrics["peak_elbow_torque_Nm"] == pytest.approx(ts["elbow_torque_Nm"].max())
    # units as the file's: degrees where the name says so
    assert ts["psi_deg"][0] == pytest.approx(r.metrics["psi_initial_deg"])
    doc = e.results_json()
    assert doc["label"] == "timeout" and doc["state_hash"] == r.state_hash
    assert r.events[-1]["type"] == "end"


def test_timeseries_is_the_csv_column_by_column(tmp_path):
    e = armscye.Episode(armscye.scenario(short_scenario(0.6)))
    r = e.run()
    e.write_outputs(str(tmp_path))
    with open(tmp_path / "timeseries.csv", newline="") as f:
        rows = list(csv.reader(f))
    header, cells = rows[0], rows[1:]
    ts = r.timeseries()
    # the same names in the same order (51 of them), as timeseries_columns() lists them
    assert list(ts) == header == armscye.timeseries_columns()
    assert len(header) == 51 and header[:3] == ["t_s", "s_policy", "s_ring"]
    # the same numbers: the file writes the shortest text that reads back as the same double
    table = np.array(cells, dtype=float)
    assert table.shape == (len(ts["t_s"]), 51)
    for j, name in enumerate(header):
        np.testing.assert_array_equal(ts[name], table[:, j], err_msg=name)


def test_state_hash_is_results_json_text():
    e = armscye.Episode(armscye.scenario(short_scenario(0.3)))
    r = e.run()
    assert re.fullmatch(r"[0-9a-f]{16}", r.state_hash)
    assert r.state_hash == e.results_json()["state_hash"] == e.state_hash()
    assert r.state_hash_int == int(r.state_hash, 16) == e.state_hash_int()
    assert armscye.state_hash_text(r.state_hash_int) == r.state_hash == r.state_hash_text


def test_scenario_dict_is_the_key_table_and_results_json_keys():
    sc = armscye.scenario(short_scenario(0.3))
    keys = armscye.scenario_dict(sc)
    assert keys["limits"]["duration_s"] == 0.3
    # the dict loads to the same settings, and results.json carries the same tree
    assert armscye.scenario_dict(armscye.scenario(keys)) == keys
    e = armscye.Episode(sc)
    assert e.results_json()["scenario"]["keys"] == keys
    rows = armscye.scenario_keys()
    names = {r["key"] for r in rows}
    assert "posture.elbow_angle_deg" in names and "arm.upper_arm_radius_m" in names
    assert all(set(r) == {"key", "type", "unit", "default", "range", "doc"} for r in rows)
    with pytest.raises(TypeError):
        armscye.scenario_dict({"seed": 1})  # a Scenario, not a dict


def test_empty_scenario_dict_is_the_defaults(tmp_path):
    # every key is optional: {} is what a file holding only format_version: 1 gives
    only_version = tmp_path / "only_version.yaml"
    only_version.write_text("format_version: 1\n")
    a, b = armscye.scenario({}), armscye.scenario(str(only_version))
    for field in ("seed", "duration_s", "dt", "policy_type", "policy_file"):
        assert getattr(a, field) == getattr(b, field), field
    np.testing.assert_array_equal(a.W_T_B_D, b.W_T_B_D)
    np.testing.assert_array_equal(a.W_T_B_I, b.W_T_B_I)
    ea, eb = armscye.Episode(a), armscye.Episode(b)
    assert ea.step(50) and eb.step(50)
    assert ea.state_hash() == eb.state_hash()
    # and armscye-dress runs such a file as the dict gives it
    dress = dress_binary()
    if dress is None:
        pytest.skip("ARMSCYE_DRESS (the armscye-dress binary) not given")
    short = tmp_path / "short.yaml"
    short.write_text("format_version: 1\nlimits: {duration_s: 0.4}\n")
    subprocess.run([dress, "--scenario", str(short), "--out", str(tmp_path / "out"), "--render",
                    "none", "--no-geometry", "--quiet"], check=True, capture_output=True)
    expected = json.loads((tmp_path / "out" / "results.json").read_text())
    r = armscye.Episode(armscye.scenario({"limits": {"duration_s": 0.4}})).run()
    assert r.state_hash == expected["state_hash"] and r.label == expected["label"]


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
    for ticks in (0, -1):
        with pytest.raises(ValueError, match=r"ticks: expected a number of control ticks >= 1"):
            e.step(ticks)
    with pytest.raises(ValueError, match="geometry_interval_s"):
        armscye.Episode(sc, geometry=True, geometry_interval_s=-1.0)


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


def test_episode_raises_input_and_setup_errors_as_armscye_dress_exits(tmp_path, source_dir):
    # bad input (armscye-dress exits 2): InputError, a ValueError naming file:line:column and key
    bad = tmp_path / "bad.yaml"
    bad.write_text("format_version: 1\nposture: {elbow_angel_deg: 90}\n")
    with pytest.raises(armscye.InputError, match=r"bad\.yaml:2:\d+: posture\.elbow_angel_deg: "
                                                 r"unknown key"):
        armscye.Episode(armscye.scenario(str(bad)))
    with pytest.raises(armscye.InputError, match="garment.file: file not found"):
        armscye.Episode(armscye.scenario({**short_scenario(0.2),
                                          "garment": {"file": str(tmp_path / "none.obj")}}))
    # valid, but the scene cannot be built (exit 3): SetupError, a RuntimeError naming the scenario
    unreachable = {**short_scenario(0.2), "interactive": {"base_m": [3, 0, 0.6]}}
    with pytest.raises(armscye.SetupError, match="^<dict>: DressingScene: robot I cannot reach") \
            as info:
        armscye.Episode(armscye.scenario(unreachable))
    assert isinstance(info.value, RuntimeError) and not isinstance(info.value, ValueError)
    (tmp_path / "bad.obj").write_text("v 0 0 0\n")
    with pytest.raises(armscye.SetupError, match="bad.obj: assimp could not read"):
        armscye.Episode(armscye.scenario({**short_scenario(0.2),
                                          "garment": {"file": str(tmp_path / "bad.obj")}}))
    tight = {**short_scenario(0.2), "garment": {"nodes": 450}, "grasp": {"radius_m": 0.001}}
    with pytest.raises(armscye.SetupError, match="no armscye node within grasp_radius"):
        armscye.Episode(armscye.scenario(tight))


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
