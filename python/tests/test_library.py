"""The library from Python gives the command line's numbers: dynamics (paper model and a
URDF arm), simulation summary and columns, a Lyapunov spectrum, linearization, a small
sweep; bad input raises ValueError with the CLI's message; a diverging run raises
DivergedError with time and state."""

import csv
import json
import math

import numpy as np
import pytest

import muav

URDF_MODEL = "python/tests/data/branched.toml"


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], np.array([[float(v) for v in r] for r in rows[1:]])


def dynamics_input(tmp_path, state, tau):
    p = tmp_path / "input.json"
    p.write_text(json.dumps({"state": list(state), "tau": list(tau)}))
    return p


@pytest.mark.parametrize("model_file", [None, URDF_MODEL])
def test_dynamics_equal_the_cli(cli, root, tmp_path, model_file):
    if model_file is None:
        model = muav.Model.paper()
        extra = []
    else:
        model = muav.Model.load(root / model_file)
        extra = ["--model", root / model_file]
    nv = model.nv
    assert len(model.state_names) == 2 * nv and model.nq == nv
    rng = np.random.default_rng(3)
    state = rng.uniform(-0.5, 0.5, 2 * nv)
    tau = rng.uniform(-1, 1, nv)
    out = cli("dynamics", "--input", dynamics_input(tmp_path, state, tau), "--jacobian", *extra)
    assert out.returncode == 0, out.stderr
    ref = json.loads(out.stdout)
    d = model.dynamics(state, tau)
    for key in ("mass_matrix", "bias", "nudot", "state_derivative", "coupling_force", "coupling_torque"):
        np.testing.assert_array_equal(getattr(d, key), np.array(ref[key]), err_msg=key)
    np.testing.assert_array_equal(model.jacobian(state, tau), np.array(ref["state_jacobian"]))


def test_model_properties():
    m = muav.Model.paper()
    assert m.joint_names and m.n_rotors == 4
    assert m.total_mass == pytest.approx(0.875 + 0.106)
    assert m.state_names[:6] == ["phi", "theta", "psi", "x", "y", "z"]


def test_simulate_equals_the_cli(cli, tmp_path):
    sc = muav.Scenario.builtin("force-tracking")
    out = cli("simulate", "--scenario", "force-tracking", "--t-end", 5, "--rate", 200,
              "--no-plots", "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    run = muav.simulate(sc, t_end=5, rate=200)
    columns, data = read_csv(tmp_path / "timeseries.csv")
    assert run.columns == columns
    np.testing.assert_array_equal(run.data, data)
    np.testing.assert_array_equal(run["contact_force"], data[:, columns.index("contact_force")])
    np.testing.assert_array_equal(run.t, data[:, 0])
    ref = json.loads((tmp_path / "summary.json").read_text())
    assert set(run.summary) == set(ref)
    for k, v in ref.items():
        if k != "wall_time_s":
            assert run.summary[k] == v, k
    df = pytest.importorskip("pandas")
    frame = run.to_pandas()
    assert list(frame.columns) == columns and len(frame) == len(data)


def test_optimize_equals_the_cli(cli, tmp_path):
    out = cli("optimize", "--scenario", "optimize-reach", "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    plan = muav.optimize(muav.Scenario.builtin("optimize-reach"))
    ref = json.loads((tmp_path / "solution.json").read_text())
    for k in ["cost", "cost_terms", "iterations", "stop_reason", "tip_final", "resimulation"]:
        assert plan[k] == ref[k], k
    with open(tmp_path / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    columns = rows[0]
    data = np.array([[float(v) if v else math.nan for v in r] for r in rows[1:]])
    nx = plan["xs"].shape[1]
    assert plan["columns"] == columns[1 : 1 + nx + plan["us"].shape[1]]
    np.testing.assert_array_equal(plan["xs"], data[:, 1 : 1 + nx])
    with pytest.raises(ValueError, match="optimal_control"):
        muav.optimize(muav.Scenario.builtin("force-tracking"))


def test_simulate_writes_files_only_when_asked(tmp_path):
    sc = muav.Scenario.builtin("trajectory-tracking")
    run = muav.simulate(sc, t_end=0.5, rate=100)
    assert len(run) == 51 and not list(tmp_path.iterdir())
    files = run.save(tmp_path / "out", figures=None, report=False)
    assert {p.name for p in map(__import__("pathlib").Path, files)} == {"timeseries.csv", "summary.json"}


def test_scenario_fields_by_dotted_key():
    sc = muav.Scenario.builtin("force-tracking")
    assert sc["wall.stiffness"] == 100.0
    sc["wall.stiffness"] = 500
    assert sc["wall.stiffness"] == 500.0
    sc["gains.joint.kp"] = 3.0
    assert sc["gains.joint.kp"] == 3.0
    sc["initial.position.2"] = 1.5
    assert sc["initial.position"] == [1.0, 1.0, 1.5]
    back = muav.Scenario.from_toml(sc.to_toml())
    assert back["wall.stiffness"] == 500.0 and back.to_toml() == sc.to_toml()
    with pytest.raises(KeyError):
        sc["wall.nothing"]


def test_bad_input_raises_the_cli_message(cli, tmp_path):
    text = muav.Scenario.builtin("force-tracking").to_toml().replace(
        "stiffness = 100.0", "stiffness = -5.0")
    bad = tmp_path / "bad.toml"
    bad.write_text(text)
    out = cli("simulate", "--config", bad, "--no-plots", "--out", tmp_path / "o")
    assert out.returncode == 2
    message = out.stderr.strip().splitlines()[-1].removeprefix("error: ")
    with pytest.raises(ValueError) as e:
        muav.Scenario.load(bad)
    assert str(e.value) == message
    # the same field set from Python: the same words after the source
    sc = muav.Scenario.builtin("force-tracking")
    with pytest.raises(ValueError) as e:
        sc["wall.stiffness"] = -5.0
    assert str(e.value).split(": ", 1)[1] == message.split(": ", 1)[1]
    assert sc["wall.stiffness"] == 100.0  # unchanged
    with pytest.raises(ValueError) as e:
        sc["wall.stifness"] = 1.0
    assert "stifness" in str(e.value)
    with pytest.raises(ValueError, match="t_end: must be a positive number"):
        muav.simulate(sc, t_end=-1.0)
    with pytest.raises(ValueError) as e:
        muav.Scenario.builtin("no-such")
    out = cli("simulate", "--scenario", "no-such")
    assert str(e.value) == out.stderr.strip().removeprefix("error: ")
    with pytest.raises(ValueError, match="state: expected 14 numbers, got 3"):
        muav.Model.paper().dynamics(np.zeros(3), np.zeros(7))


def test_a_diverging_run_raises_with_time_and_state(cli, tmp_path):
    sc = muav.Scenario.builtin("trajectory-tracking")
    sc["envelope.max_position_error"] = 1e-4
    with pytest.raises(muav.DivergedError) as e:
        muav.simulate(sc)
    err = e.value
    assert 0 < err.time < 20
    assert set(err.state) >= {"phi", "theta", "x", "z", "a"}
    bad = tmp_path / "div.toml"
    bad.write_text(sc.to_toml())
    out = cli("simulate", "--config", bad, "--no-plots", "--out", tmp_path / "o")
    assert out.returncode == 1
    assert str(err) == out.stderr.strip().splitlines()[-1].removeprefix("error: ")


def test_lyapunov_equals_the_cli(cli, tmp_path):
    out = cli("lyapunov", "--system", "lorenz", "--t-end", 110, "--no-plots", "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    ref = json.loads((tmp_path / "spectrum.json").read_text())
    s = muav.lyapunov("lorenz", t_end=110)
    np.testing.assert_array_equal(s.exponents, ref["exponents"])
    assert s.sum == ref["sum"] and s.trace_average == ref["trace_average"]
    np.testing.assert_array_equal(s.history, np.array(ref["history"]["exponents"]))
    assert [a["dominant"] for a in s.attribution] == [a["dominant"] for a in ref["attribution"]]
    d = s.to_dict()
    assert d["exponents"] == ref["exponents"] and d["system"] == ref["system"]


def test_vehicle_lyapunov_equals_the_cli(cli, tmp_path):
    out = cli("lyapunov", "--scenario", "lyapunov-hold", "--t-end", 2, "--no-plots", "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    ref = json.loads((tmp_path / "spectrum.json").read_text())
    s = muav.lyapunov(muav.Scenario.builtin("lyapunov-hold"), t_end=2)
    np.testing.assert_allclose(s.exponents, ref["exponents"], rtol=0, atol=1e-12)
    assert s.state_names == ref["state_names"]
    assert s.attribution[0]["weights"].keys() <= set(s.state_names)
    assert abs(s.sum - s.trace_average) < 1e-6 * max(1, abs(s.sum))


def test_linearize_equals_the_cli(cli):
    out = cli("linearize", "--scenario", "force-tracking")
    assert out.returncode == 0, out.stderr
    ref = json.loads(out.stdout)
    lin = muav.linearize(muav.Scenario.builtin("force-tracking"))
    assert lin.state_names == ref["state_names"]
    np.testing.assert_array_equal(lin.jacobian, np.array(ref["jacobian"]))
    eig = np.array([complex(re, im) for re, im in ref["eigenvalues"]])
    np.testing.assert_array_equal(lin.eigenvalues, eig)


def test_sweep_equals_the_cli(cli, tmp_path):
    out = cli("sweep", "--x", "amplitude:0:2:3", "--y", "frequency:0.5:5:2", "--t-end", 2,
              "--out", tmp_path)
    assert out.returncode == 0, out.stderr
    columns, rows = read_csv_optional(tmp_path / "sweep.csv")
    m = muav.sweep(muav.Scenario.builtin("lyapunov-sine"), x=("amplitude", 0, 2, 3),
                   y=("frequency", 0.5, 5, 2), t_end=2)
    assert m.values.shape == (2, 3)
    for r in rows:
        i, j = int(r[0]), int(r[1])
        assert m.x[i] == r[2] and m.y[j] == r[3]
        assert m.values[j, i] == r[4]


def read_csv_optional(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return rows[0], [[float(v) if v else math.nan for v in r] for r in rows[1:]]


def interrupt_after_start(code):
    """Runs `code` in a fresh interpreter after `import muav`, sends SIGINT half a second
    after the import, and returns (return code, stdout, stderr, seconds from the signal to
    the exit)."""
    import signal
    import subprocess
    import sys
    import time

    script = "import muav\nprint('start', flush=True)\n" + code
    p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True)
    assert p.stdout.readline().strip() == "start"
    time.sleep(0.5)
    sent = time.perf_counter()
    p.send_signal(signal.SIGINT)
    out, err = p.communicate(timeout=60)
    return p.returncode, out, err, time.perf_counter() - sent


def test_ctrl_c_interrupts_a_long_simulation():
    code = "muav.simulate(muav.Scenario.builtin('force-tracking'), t_end=1e5, rate=1)\n"
    rc, _, err, elapsed = interrupt_after_start(code)
    assert elapsed < 5  # the 1e5-s run would take minutes
    assert rc != 0 and "KeyboardInterrupt" in err


def test_ctrl_c_stops_a_long_lyapunov_run():
    # after the interrupt the process must be idle: the computation stopped, not left running
    # (a run of minutes: a long Lorenz run ends at its step limit within half a second)
    code = (
        "import time\n"
        "try:\n"
        "    muav.lyapunov(muav.Scenario.builtin('lyapunov-hold'), t_end=1e6)\n"
        "except KeyboardInterrupt:\n"
        "    c0 = time.process_time(); time.sleep(1.0)\n"
        "    print('cpu', time.process_time() - c0, flush=True)\n"
    )
    _, out, err, elapsed = interrupt_after_start(code)
    assert elapsed < 5, err
    cpu = float(out.split()[-1])
    assert cpu < 0.3, f"{cpu} s of CPU in the second after Ctrl-C: {out} {err}"


def test_simulate_runs_mpc_and_reports_its_steps():
    run = muav.simulate(muav.Scenario.builtin("mpc-force"), t_end=0.5, rate=100)
    m = run.summary["mpc"]
    assert m["steps"] == 50 and m["iterations_mean"] == 1.0 and m["iterations_max"] == 1
    assert 0.0 < m["step_time_median_s"] <= m["step_time_max_s"]
    assert "mpc" not in muav.simulate(muav.Scenario.builtin("force-tracking"), t_end=0.1).summary
