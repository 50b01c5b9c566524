"""The Python package against the CLI: the same numbers, the same error messages; pickling,
Dask, the GIL and Ctrl-C. Run by .ci/run in the test venv:
HYPERBEAM_BIN=target/release/hyperbeam python -m pytest python/tests
"""

import inspect
import json
import os
import pickle
import shutil
import signal
import subprocess
import sys
import textwrap
import threading
import time
from pathlib import Path

import numpy as np
import pytest

import hyperbeam_sim as hb

ROOT = Path(__file__).resolve().parents[2]
BIN = os.environ.get("HYPERBEAM_BIN", str(ROOT / "target" / "release" / "hyperbeam"))
SCENARIOS = sorted(p for p in (ROOT / "scenarios").glob("*.toml") if not p.name.endswith(".study.toml"))
# The keys of summary.json that are the run's (the CLI adds scenario, files; wall_s is a clock).
NOT_COMPARED = {"scenario", "files", "wall_s"}


def cli(*args, check=True):
    return subprocess.run([BIN, *args], capture_output=True, text=True, check=check)


def cli_summary(scenario: Path, out: Path) -> dict:
    cli("run", str(scenario), "--no-mcap", "--no-rrd", "--out", str(out))
    return json.loads((out / "summary.json").read_text())


def test_every_committed_scenario_is_bit_identical_to_the_cli(tmp_path):
    assert len(SCENARIOS) >= 6
    for path in SCENARIOS:
        expected = cli_summary(path, tmp_path / path.stem)
        result = hb.run(hb.Scenario.load(path))
        got = result.summary
        assert set(got) == set(expected) - {"scenario", "files"}, path
        for key in set(expected) - NOT_COMPARED:
            # json.loads of the same shortest-round-trip text: equal floats are equal bits.
            assert got[key] == expected[key], (path.name, key, got[key], expected[key])
        assert result.t.shape == result.g.shape == result.mach.shape
        assert result.g[-1] == expected["final_log_growth"]
        assert result.frequency_hz.shape == (len(result.modes_t), got["modes"])
        if expected["worst_case"] is not None:
            # G(t) >= g(t) at every sample (docs/model.md §5).
            assert np.all(result.G >= result.g - 1e-12)


def test_bad_scenarios_raise_the_cli_message(tmp_path):
    text = (ROOT / "scenarios/x51a-boost-ma6.toml").read_text().replace("\"../assets", f"\"{ROOT}/assets")
    bad = tmp_path / "bad.toml"
    assert "modes = 6" in text
    bad.write_text(text.replace("modes = 6", "modes = 0"))
    done = cli("run", str(bad), "--out", str(tmp_path / "o"), check=False)
    assert done.returncode == 2
    cli_message = done.stderr.strip().removeprefix("error: ")
    with pytest.raises(hb.ScenarioError) as raised:
        hb.Scenario.load(bad)
    assert str(raised.value) == cli_message
    assert "analysis.modes" in cli_message, cli_message
    # A key path that does not exist, and a value out of range, through with_values.
    good = hb.Scenario.load(ROOT / "scenarios/x51a-boost-ma6.toml")
    with pytest.raises(hb.ScenarioError, match="no such key"):
        good.with_values({"flight.nope": 1.0})
    with pytest.raises(hb.ScenarioError, match=r"segment\[2\]\.section\.wall_m. = 0.5: expected a thickness in"):
        good.with_values({"vehicle.segment[2].section.wall_m": 0.5})
    with pytest.raises(hb.ScenarioError, match="must be a number in"):
        hb.modes(good, mach=-1.0)


def test_piston_theory_needs_an_altitude_the_frozen_state_does_not_take():
    text = (ROOT / "scenarios/x51a-boost-ma6.toml").read_text().replace("\"../assets", f"\"{ROOT}/assets")
    assert 'preset = "paper"' in text
    loaded = hb.Scenario.from_text(text.replace('preset = "paper"', 'preset = "paper"\naerodynamics = "piston_theory"'))
    with pytest.raises(hb.ScenarioError, match="needs the altitude"):
        hb.modes(loaded, mach=3.0)
    with pytest.raises(hb.ScenarioError, match="needs the altitude"):
        hb.matrices(loaded, mach=3.0)


def test_with_values_is_the_scenario_written_by_hand(tmp_path):
    base = ROOT / "scenarios/x51a-boost-ma6.toml"
    by_hand = tmp_path / "by-hand.toml"
    by_hand.write_text(
        base.read_text().replace("\"../assets", f"\"{ROOT}/assets").replace("accel_m_s2 = 200.0", "accel_m_s2 = 400.0")
    )
    changed = hb.Scenario.load(base).with_values({"flight.accel_m_s2": 400.0})
    assert changed.t_end_s == pytest.approx(5.1, abs=1e-12)
    a = hb.run(changed, until_s=1.0).summary
    b = hb.run(hb.Scenario.load(by_hand), until_s=1.0).summary
    for key in set(a) - NOT_COMPARED:
        assert a[key] == b[key], key


def test_a_pickled_scenario_needs_no_files(tmp_path):
    # A copy of the scenario and its files, pickled, then the files removed.
    work = tmp_path / "work"
    shutil.copytree(ROOT / "scenarios", work / "scenarios")
    shutil.copytree(ROOT / "assets", work / "assets", symlinks=False)
    scenario = hb.Scenario.load(work / "scenarios/x51a-boost-ma6.toml")
    data = pickle.dumps(scenario)
    shutil.rmtree(work)
    again = pickle.loads(data)
    assert "[vehicle.inline]" in again.text or "inline" in again.text
    a = hb.run(again, until_s=0.5).summary
    b = hb.run(hb.Scenario.load(ROOT / "scenarios/x51a-boost-ma6.toml"), until_s=0.5).summary
    for key in set(a) - NOT_COMPARED:
        assert a[key] == b[key], key


def test_modes_and_matrices_match_the_cli(tmp_path):
    scenario = hb.Scenario.load(ROOT / "scenarios/x51a-boost-ma6.toml")
    done = cli("modes", "--scenario", str(ROOT / "scenarios/x51a-boost-ma6.toml"), "--mach", "2", "--json")
    expected = json.loads(done.stdout)
    got = hb.modes(scenario, mach=2.0)
    assert list(got["frequency_hz"]) == [m["frequency_hz"] for m in expected["modes"]]
    assert list(got["k_diagonal"]) == expected["k_diagonal"]
    m, c, k = hb.matrices(scenario, mach=2.0)
    assert m.shape == c.shape == k.shape == (6, 6)
    assert list(np.diag(k)) == expected["k_diagonal"]
    # A cached model: the same object answers again, and a Model answers the same.
    assert list(hb.Model(scenario).modes(mach=2.0)["frequency_hz"]) == list(got["frequency_hz"])


def test_a_vehicle_file_and_the_default_vehicle_give_the_same_modes():
    by_file = hb.modes(str(ROOT / "assets/vehicles/x51a.toml"), mach=3.0)
    default = hb.modes(None, mach=3.0)
    assert list(by_file["frequency_hz"]) == list(default["frequency_hz"])
    with pytest.raises(hb.ScenarioError, match="nowhere.toml"):
        hb.modes(str(ROOT / "nowhere.toml"), mach=3.0)
    with pytest.raises(TypeError):
        hb.modes(3.0, mach=3.0)


# A value just past each frozen-state key's range: (Python keyword, CLI option, value).
FROZEN_OUT_OF_RANGE = [
    ("mach", "--mach", 100.5),
    ("speed_m_s", "--speed-m-s", -2e-7),
    ("accel_m_s2", "--accel-m-s2", 100001.0),
    ("fuel_kg_m", "--fuel-kg-m", -5.0),
    ("thermal_mach", "--thermal-mach", 1e300),
    ("speed_of_sound_m_s", "--speed-of-sound-m-s", 0.5),
]


@pytest.mark.parametrize("keyword, option, value", FROZEN_OUT_OF_RANGE)
def test_the_cli_and_python_refuse_a_frozen_value_with_the_same_message(keyword, option, value):
    """Guards against the two edges checking the frozen state apart: a range or a message of
    one that drifts from the other's. The CLI's exit-2 message with its option is Python's with
    its keyword, for both Model.modes and the module's modes and matrices."""
    path = ROOT / "scenarios/x51a-boost-ma6.toml"
    done = cli("modes", "--scenario", str(path), option, repr(value), check=False)
    assert done.returncode == 2, done.stderr
    cli_message = done.stderr.strip().removeprefix("error: ")
    assert cli_message.startswith(f"{option} = "), cli_message
    assert ": must be a number in [" in cli_message, cli_message
    scenario = hb.Scenario.load(path)
    for call in (hb.modes, hb.matrices):
        with pytest.raises(hb.ScenarioError) as raised:
            call(scenario, **{keyword: value})
        assert str(raised.value) == keyword + cli_message.removeprefix(option), call
    with pytest.raises(hb.ScenarioError) as raised:
        hb.Model(scenario).modes(**{keyword: value})
    assert str(raised.value) == keyword + cli_message.removeprefix(option)


def test_the_default_speed_of_sound_is_the_clis():
    """Guards against the default of speed_of_sound_m_s drifting from the CLI's, in the
    signatures (the compiled Model's methods write it as a literal: pyo3 shows a default only
    then), in the package's constant or in the numbers."""
    help_text = cli("modes", "--help").stdout
    cli_default = float(help_text.split("--speed-of-sound-m-s", 1)[1].split("[default: ", 1)[1].split("]", 1)[0])
    assert hb.DEFAULT_SPEED_OF_SOUND_M_S == cli_default
    for function in (hb.modes, hb.matrices, hb.Model.modes, hb.Model.matrices):
        default = inspect.signature(function).parameters["speed_of_sound_m_s"].default
        assert default == cli_default, function
    assert hb.modes(None, mach=2.0)["speed_m_s"] == 2.0 * cli_default


def test_the_module_functions_take_the_model_keywords_and_the_flight_state_keywords():
    """Guards against the Python `modes`/`matrices` and the compiled Model drifting apart: the
    module-level functions take Model's three arguments and its methods' flight state, with the
    same defaults, keyword-only after the first."""
    model = inspect.signature(hb.Model).parameters
    for function, method in ((hb.modes, hb.Model.modes), (hb.matrices, hb.Model.matrices)):
        parameters = inspect.signature(function).parameters
        state = {k: v.default for k, v in inspect.signature(method).parameters.items() if k != "self"}
        assert {k: v.default for k, v in parameters.items() if k in state} == state, function
        assert set(parameters) == set(state) | set(model), function
        assert [k for k, v in parameters.items() if v.kind is v.POSITIONAL_OR_KEYWORD] == ["scenario_or_vehicle"]
        assert all(parameters[k].default == model[k].default for k in model), function
    with pytest.raises(TypeError):
        hb.modes(None, 2.0)


def test_a_numerical_failure_raises_with_the_flight_state(tmp_path):
    # The CLI's testing hook: K(n, n) becomes NaN from t = 0.3 s on.
    path = ROOT / "scenarios/x51a-boost-ma6.toml"
    env = dict(os.environ, HYPERBEAM_INJECT_FAULT="nonfinite@0.3")
    done = subprocess.run(
        [BIN, "run", str(path), "--no-mcap", "--no-rrd", "--out", str(tmp_path)], env=env, capture_output=True, text=True
    )
    assert done.returncode == 1
    expected = json.loads((tmp_path / "summary.json").read_text())
    code = textwrap.dedent(
        f"""
        import json, hyperbeam_sim as hb
        try:
            hb.run(hb.Scenario.load({str(path)!r}))
        except hb.NumericalError as e:
            print(json.dumps([str(e), e.kind, e.t_s, e.mach, e.speed_m_s, e.accel_m_s2, list(e.fuel_kg_m), e.result.summary["status"], float(e.result.t[-1])]))
        """
    )
    got = json.loads(subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True).stdout)
    message, kind, t_s, mach, speed, accel, fuel, status, last_sample = got
    assert (message, kind) == (expected["error"]["message"], expected["error"]["kind"])
    assert kind == "non_finite"
    assert (t_s, mach, status) == (expected["t_end_s"], expected["mach_end"], "failed")
    # The flight state at the failure against the boost's closed form (from rest at 200 m/s²,
    # 250.8 kg/m burning at 8.4 kg/(m s) on region ab), not through the constants it is made of.
    assert speed == pytest.approx(200.0 * t_s, rel=1e-12)
    assert accel == 200.0
    assert fuel == pytest.approx([250.8 - 8.4 * t_s], rel=1e-12)
    # The samples up to the failure are kept: the last one at or just before it.
    assert 0.29 <= last_sample <= t_s


def test_the_gil_is_released_during_a_run():
    scenario = hb.Scenario.load(ROOT / "scenarios/x51a-boost-ma6.toml")
    ticks = []
    finished = threading.Event()

    def count():
        while not finished.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    hb.run(scenario)
    end = time.perf_counter()
    finished.set()
    counter.join()
    during = [t for t in ticks if start < t < end]
    # A held GIL would freeze the counter for the whole run (about 0.5 s); released, it ticks
    # about once a millisecond. 50 ticks is a tenth of that.
    assert len(during) > 50, (len(during), end - start)


def test_ctrl_c_raises_keyboard_interrupt_during_a_run():
    # In a child, so the SIGINT cannot reach pytest: a reference-integrator boost at 20 modes
    # takes minutes; SIGINT after 0.5 s must end it with KeyboardInterrupt. The child installs
    # Python's handler itself: started from a shell's background job, it inherits SIGINT
    # ignored, and Python then installs none (the run went on for minutes, 2026-12-18).
    code = textwrap.dedent(
        f"""
        import os, signal, threading, time, hyperbeam_sim as hb
        s = hb.Scenario.load({str(ROOT / 'scenarios/x51a-boost-ma6.toml')!r}).with_values({{"analysis.modes": 20}})
        signal.signal(signal.SIGINT, signal.default_int_handler)
        threading.Timer(0.5, lambda: os.kill(os.getpid(), signal.SIGINT)).start()
        start = time.perf_counter()
        try:
            hb.run(s, integrator="reference")
            print("finished")
        except KeyboardInterrupt:
            print("interrupted", time.perf_counter() - start)
        """
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    words = done.stdout.split()
    assert words and words[0] == "interrupted", done.stdout + done.stderr
    # The bound is on a hang, not a measurement: the run alone would take minutes.
    assert float(words[1]) < 30.0


def test_dask_local_cluster_gives_the_serial_numbers():
    distributed = pytest.importorskip("distributed")
    base = hb.Scenario.load(ROOT / "scenarios/x51a-boost-ma6.toml")
    scenarios = [base.with_values({"flight.accel_m_s2": a}) for a in np.linspace(150.0, 400.0, 8)]

    def final_growth(s):
        import hyperbeam_sim

        r = hyperbeam_sim.run(s, until_s=1.0).summary
        return r["final_log_growth"], r["steps"]

    serial = [final_growth(s) for s in scenarios]
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cluster:
        with distributed.Client(cluster) as client:
            parallel = client.gather(client.map(final_growth, scenarios))
    assert parallel == serial


def test_g_and_worst_case_g_over_time_are_the_cli_recording(tmp_path):
    """Defect guarded: the package's g(t) or G(t) sampled at other times, or computed otherwise
    than the CLI's (the summary compares only their final values). The boost's first second
    through the CLI, its MCAP `/response` read with the `mcap` reader: t, g and G at every
    sample equal the package's arrays, bit for bit (both are the shortest round-trip text of
    the same doubles)."""
    from mcap.reader import make_reader

    path = ROOT / "scenarios" / "x51a-boost-ma6.toml"
    out = tmp_path / "boost"
    cli("run", str(path), "--no-rrd", "--until-s", "1.0", "--out", str(out))
    t, g, big_g = [], [], []
    with open(out / "flight.mcap", "rb") as f:
        for _, _, message in make_reader(f).iter_messages(topics=["/response"]):
            m = json.loads(message.data)
            t.append(m["t_s"])
            g.append(m["log_growth"])
            big_g.append(m["worst_case_log_growth"])
    result = hb.run(hb.Scenario.load(path), until_s=1.0)
    assert len(t) == len(result.t) == 1001
    np.testing.assert_array_equal(result.t, t)
    np.testing.assert_array_equal(result.g, g)
    np.testing.assert_array_equal(result.G, big_g)
    assert big_g[-1] > g[-1]
