"""muav and its peers (MuJoCo, Pinocchio, RotorPy, Python + scipy + Pinocchio), measured in one run.

What each side does (all single-threaded, the sides taken in turn within each round, the
figures ranges over the rounds, each figure of a round itself a median or a best of several):

- forward dynamics of the default model (the paper's vehicle and one-joint arm,
  examples/models/paper_arm.toml + paper_arm.urdf): muav's `forward_dynamics_ns` and
  `forward_dynamics_aba_ns` from `muav bench`, against Pinocchio's `aba` on the model Pinocchio
  builds from the same URDF with a free-flyer root, timed from C++ (a small program compiled
  here against the wheel's headers, -O3 -march=native; skipped with --no-cxx) and from Python
  (binding and array conversion included). Checked first: at random states the accelerations
  of `muav dynamics`, of Pinocchio from Python and of the C++ program agree.
- a 20-s run: muav's `scenario_trajectory_tracking_ms` (the closed loop with its controllers and
  the wall contact, DOPRI5 at rtol 1e-6), against MuJoCo simulating the same vehicle and arm
  (MJCF below) for 20 s by RK4 at 1 ms under a constant thrust equal to the weight, from the
  arm at 0.5 rad: no controller, no contact, no rotors (one force along the body z axis).
  MuJoCo rejects the paper's arm inertia diag(0, J, 0); its arm has diag(J/2, J, J/2), which
  changes nothing in this run (it stays in the x-z plane, where only J acts). Timed as
  `mujoco.rollout` (the stepping loop in C) and as a Python loop of `mj_step`.
- the same open-loop 20-s run by Python + scipy + Pinocchio: `solve_ivp` (RK45, rtol 1e-6,
  atol 1e-8) of the plant with Pinocchio's ABA (base attitude as a quaternion). Checked: its
  positions agree with MuJoCo's along the run. It covers the multibody dynamics only, not the
  paper's controllers, the contact or a Lyapunov spectrum.
- RotorPy: a 20-s hover of its own Crazyflie quadrotor (no arm) under its SE(3) controller at its
  default 100 Hz (`Environment.run`, which integrates each control period with
  `scipy.integrate.solve_ivp` and simulates the IMU and motion capture).
- muav's `lyapunov_hold_ms` (23 exponents at hover over 20 s) and `plant_rhs_ns`, for reference
  (no peer here computes a spectrum), and the ranges of every other `muav bench` figure.

    python3 -m venv /tmp/peers
    /tmp/peers/bin/pip install mujoco==4.2.0 pin==4.1.0 rotorpy==3.0.0 scipy==1.17.1 \\
        numpy==2.4.6 cmeel-eigen==3.4.1
    /tmp/peers/bin/python python/benchmarks/peers.py --muav target/release/muav

Writes python/benchmarks/results/peers.json (--out): each figure's range over the rounds, the
cross-checks, the peers' versions.
"""

import argparse
import json
import os
import pathlib
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import tomllib

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_v] = "1"

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[2]
MODEL_TOML = ROOT / "examples" / "models" / "paper_arm.toml"
T_END, DT, A0 = 20.0, 1e-3, 0.5

MJCF = """<mujoco model="paper_muav">
  <option timestep="{dt}" integrator="RK4" gravity="0 0 -{g}"/>
  <worldbody>
    <body name="vehicle">
      <freejoint name="base"/>
      <inertial pos="0 0 0" mass="{m1}" diaginertia="{ix} {iy} {iz}"/>
      <site name="thrust"/>
      <body name="arm">
        <joint name="shoulder" type="hinge" axis="{axis}"/>
        <inertial pos="{com}" mass="{m2}" diaginertia="{jh} {j} {jh}"/>
      </body>
    </body>
  </worldbody>
  <actuator><general site="thrust" gear="0 0 1 0 0 0"/></actuator>
</mujoco>"""

CXX = pathlib.Path(__file__).with_name("peers_aba.cpp")


def paper_model():
    """The default model as Pinocchio builds it from the URDF, with the base of the TOML file."""
    import pinocchio as pin

    spec = tomllib.loads(MODEL_TOML.read_text())
    model = pin.buildModelFromUrdf(
        str(MODEL_TOML.with_name(spec["arm"]["urdf"])), pin.JointModelFreeFlyer()
    )
    base = spec["base"]
    model.inertias[1] = pin.Inertia(base["mass"], np.zeros(3), np.diag(base["inertia"]))
    model.gravity.linear[:] = [0.0, 0.0, -spec["gravity"]]
    return model


def to_pinocchio(x, tau):
    """muav's state [φ θ ψ, x y z, a, p q r, u v w, b] and force [torque, force, joint] in
    Pinocchio's order: q = [position, quaternion xyzw, a], v = [u v w, p q r, b], τ likewise."""
    import pinocchio as pin

    rot = pin.rpy.rpyToMatrix(*x[0:3])
    q = np.concatenate([x[3:6], pin.Quaternion(rot).coeffs(), [x[6]]])
    v = np.concatenate([x[10:13], x[7:10], [x[13]]])
    t = np.concatenate([tau[3:6], tau[0:3], [tau[6]]])
    return q, v, t


def from_pinocchio(a):
    """An acceleration in Pinocchio's order, in muav's ν̇ order [ṗ q̇ ṙ, u̇ v̇ ẇ, ḃ]."""
    return np.concatenate([a[3:6], a[0:3], a[6:]])


def muav_nudot(muav, x, tau, work):
    """ν̇ of `muav dynamics` at the state x under the generalized force tau."""
    path = work / "state.json"
    path.write_text(json.dumps({"state": list(x), "tau": list(tau)}))
    out = subprocess.run(
        [muav, "dynamics", "--input", str(path)], capture_output=True, text=True, check=True
    )
    return np.array(json.loads(out.stdout)["nudot"])


def random_states(n):
    """n random states and generalized forces (angles within ±1 rad, hover thrust added)."""
    rng = np.random.default_rng(27)
    out = []
    for _ in range(n):
        x, tau = rng.uniform(-1, 1, 14), rng.uniform(-1, 1, 7)
        tau[5] += 9.6
        out.append((x, tau))
    return out


def build_cxx():
    """The C++ ABA timer compiled against the Pinocchio wheel's headers (cached in
    ~/.cache/muav-peers): its path, or None."""
    import hashlib
    import sysconfig

    inc = pathlib.Path(sysconfig.get_paths()["purelib"]) / "cmeel.prefix" / "include"
    compiler = shutil.which("g++") or shutil.which("c++")
    if compiler is None or not (inc / "eigen3").exists():
        print("no C++ compiler or no Eigen headers (pip install cmeel-eigen): C++ side skipped")
        return None
    defs = [
        "-DBOOST_MPL_LIMIT_LIST_SIZE=30",
        "-DBOOST_MPL_LIMIT_VECTOR_SIZE=30",
        "-DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS",
        "-DBOOST_FUSION_INVOKE_MAX_ARITY=12",
    ]
    cmd = [compiler, "-O3", "-march=native", "-DNDEBUG", "-std=c++17", *defs]
    cmd += [f"-I{inc}", f"-I{inc / 'eigen3'}", str(CXX)]
    key = hashlib.sha256((" ".join(cmd) + CXX.read_text()).encode()).hexdigest()[:16]
    exe = pathlib.Path.home() / ".cache" / "muav-peers" / f"peers_aba-{key}"
    if not exe.exists():
        exe.parent.mkdir(parents=True, exist_ok=True)
        print("compiling the C++ ABA timer (a few minutes) ...", flush=True)
        done = subprocess.run([*cmd, "-o", str(exe)], check=False, capture_output=True, text=True)
        if done.returncode != 0:
            sys.exit(f"compiling {CXX.name} failed:\n{done.stderr}")
    return exe


def cxx_aba(exe, model, q, v, t):
    """The C++ program's acceleration (Pinocchio's order) and median ns per `aba` call."""
    words = list(model.gravity.linear)
    for k in (1, 2):
        inertia = model.inertias[k]
        words += [inertia.mass, *inertia.lever, *inertia.inertia.flatten()]
        if k == 1:
            words += [*model.jointPlacements[2].translation, *model.joints[2].extract().axis]
    words += [*q, *v, *t]
    out = subprocess.run(
        [str(exe)],
        input=" ".join(repr(float(w)) for w in words),
        capture_output=True,
        text=True,
        check=True,
    ).stdout.split("\n")
    return np.array([float(w) for w in out[0].split()]), float(out[1])


def python_aba_ns(model, q, v, t, batches=21, per_batch=20_000):
    """Median ns per `pinocchio.aba` call from Python over batches of calls."""
    import pinocchio as pin

    data = model.createData()
    times = []
    for _ in range(batches):
        start = time.perf_counter_ns()
        for _ in range(per_batch):
            pin.aba(model, data, q, v, t)
        times.append((time.perf_counter_ns() - start) / per_batch)
    return statistics.median(times)


def check_dynamics(muav, model, exe, work):
    """Largest |Δν̇| between `muav dynamics`, Pinocchio from Python and the C++ program at random
    states; asserts agreement to round-off."""
    import pinocchio as pin

    data = model.createData()
    worst = {"python": 0.0, "cxx": 0.0}
    for x, tau in random_states(5):
        ours = muav_nudot(muav, x, tau, work)
        q, v, t = to_pinocchio(x, tau)
        scale = 1.0 + np.abs(ours).max()
        worst["python"] = max(
            worst["python"],
            np.abs(from_pinocchio(pin.aba(model, data, q, v, t)) - ours).max() / scale,
        )
        if exe is not None:
            worst["cxx"] = max(
                worst["cxx"],
                np.abs(from_pinocchio(cxx_aba(exe, model, q, v, t)[0]) - ours).max() / scale,
            )
    assert max(worst.values()) < 1e-10, f"muav and Pinocchio disagree: {worst}"
    return worst


def mujoco_model():
    """MuJoCo's model of the paper's vehicle and arm (the arm's inertia made realisable)."""
    import mujoco

    spec = tomllib.loads(MODEL_TOML.read_text())
    pm = paper_model()
    arm = pm.inertias[2]
    j = arm.inertia[1, 1]
    ix, iy, iz = spec["base"]["inertia"]
    xml = MJCF.format(
        dt=DT,
        g=spec["gravity"],
        m1=spec["base"]["mass"],
        ix=ix,
        iy=iy,
        iz=iz,
        axis=" ".join(map(str, pm.joints[2].extract().axis)),
        com=" ".join(map(str, arm.lever)),
        m2=arm.mass,
        j=j,
        jh=j / 2,
    )
    return mujoco.MjModel.from_xml_string(xml)


def check_mujoco(m):
    """Largest |Δq̈| between MuJoCo's forward dynamics and Pinocchio's ABA on MuJoCo's inertias
    at random states; asserts agreement to round-off."""
    import mujoco
    import pinocchio as pin

    pm = paper_model()
    arm = pm.inertias[2]
    j = arm.inertia[1, 1]
    pm.inertias[2] = pin.Inertia(arm.mass, arm.lever, np.diag([j / 2, j, j / 2]))
    pd, d = pm.createData(), mujoco.MjData(m)
    worst = 0.0
    for x, tau in random_states(5):
        q, v, t = to_pinocchio(x, tau)
        a = pin.aba(pm, pd, q, v, t)
        rot = pin.Quaternion(q[3:7]).toRotationMatrix()
        d.qpos[:3], d.qpos[3:7], d.qpos[7] = q[:3], [q[6], *q[3:6]], q[7]
        d.qvel[:3], d.qvel[3:6], d.qvel[6] = rot @ v[:3], v[3:6], v[6]
        d.qfrc_applied[:3], d.qfrc_applied[3:6], d.qfrc_applied[6] = rot @ t[:3], t[3:6], t[6]
        mujoco.mj_forward(m, d)
        # MuJoCo's free joint: world-frame linear velocity, body-frame angular velocity
        ours = np.concatenate([rot @ (a[:3] + np.cross(v[3:6], v[:3])), a[3:]])
        worst = max(worst, np.abs(d.qacc - ours).max() / (1.0 + np.abs(ours).max()))
    assert worst < 1e-10, f"MuJoCo and Pinocchio disagree: {worst}"
    return worst


def hover_thrust():
    spec = tomllib.loads(MODEL_TOML.read_text())
    return (spec["base"]["mass"] + paper_model().inertias[2].mass) * spec["gravity"]


def mujoco_runs(m, repeats=3):
    """Best wall time in s of the 20-s run by `mujoco.rollout` and by a Python loop of
    `mj_step`, and the vehicle's position every 0.5 s."""
    import mujoco
    from mujoco import rollout

    d = mujoco.MjData(m)
    steps, thrust = round(T_END / DT), hover_thrust()
    what = mujoco.mjtState.mjSTATE_FULLPHYSICS
    mujoco.mj_resetData(m, d)
    d.qpos[7] = A0
    state0 = np.empty(mujoco.mj_stateSize(m, what))
    mujoco.mj_getState(m, d, state0, what)
    ctrl = np.full((1, steps, 1), thrust)
    best_c = best_py = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        states, _ = rollout.rollout(m, d, state0[None], ctrl)
        best_c = min(best_c, time.perf_counter() - start)
        mujoco.mj_resetData(m, d)
        d.qpos[7], d.ctrl[0] = A0, thrust
        start = time.perf_counter()
        for _ in range(steps):
            mujoco.mj_step(m, d)
        best_py = min(best_py, time.perf_counter() - start)
    every = round(0.5 / DT)
    # rollout's state: time, then qpos
    positions = states[0, every - 1 :: every, 1:4]
    assert np.allclose(positions[-1], d.qpos[:3], rtol=0, atol=1e-12)
    return best_c, best_py, positions


def scipy_run(model, repeats=3):
    """Best wall time in s of the open-loop 20-s run by scipy's RK45 with Pinocchio's ABA, its
    number of evaluations, and the vehicle's position every 0.5 s."""
    import pinocchio as pin
    from scipy.integrate import solve_ivp

    data = model.createData()
    tau = np.zeros(7)
    tau[2] = hover_thrust()

    def rhs(_t, y):
        q, v = y[:8].copy(), y[8:]
        q[3:7] /= np.linalg.norm(q[3:7])
        acc = pin.aba(model, data, q, v, tau)
        qv, w, om = q[3:6], q[6], v[3:6]
        rot = pin.Quaternion(q[3:7]).toRotationMatrix()
        return np.concatenate([rot @ v[:3], w * om + np.cross(qv, om), [-qv @ om], v[6:], acc])

    y0 = np.zeros(15)
    y0[6], y0[7] = 1.0, A0
    grid = np.arange(0.5, T_END + 1e-9, 0.5)
    best = np.inf
    for _ in range(repeats):
        start = time.perf_counter()
        sol = solve_ivp(rhs, (0, T_END), y0, rtol=1e-6, atol=1e-8, t_eval=grid)
        best = min(best, time.perf_counter() - start)
    assert sol.success
    return best, sol.nfev, sol.y[:3].T


def rotorpy_run():
    """Wall time in s of RotorPy's 20-s hover of its Crazyflie, and its final position."""
    from rotorpy.controllers.quadrotor_control import SE3Control
    from rotorpy.environments import Environment
    from rotorpy.trajectories.hover_traj import HoverTraj
    from rotorpy.vehicles.crazyflie_params import quad_params
    from rotorpy.vehicles.multirotor import Multirotor

    env = Environment(
        vehicle=Multirotor(quad_params),
        controller=SE3Control(quad_params),
        trajectory=HoverTraj(),
        sim_rate=100,
    )
    start = time.perf_counter()
    result = env.run(t_final=T_END)
    took = time.perf_counter() - start
    assert abs(result["time"][-1] - T_END) < 1e-6
    return took, result["state"]["x"][-1]


def muav_bench(muav):
    """`muav bench --json`: its medians."""
    out = subprocess.run(
        [muav, "bench", "--json"],
        capture_output=True,
        text=True,
        check=True,
        env={**os.environ, "RAYON_NUM_THREADS": "1"},
    )
    return json.loads(out.stdout)


# Ratios of two sides' figures within each round: less sensitive to the machine's load than either.
RATIOS = {
    "pinocchio_aba_cxx_over_muav_aba": ("pinocchio_aba_cxx_ns", "muav_forward_dynamics_aba_ns"),
    "pinocchio_aba_cxx_over_muav_forward_dynamics": (
        "pinocchio_aba_cxx_ns",
        "muav_forward_dynamics_ns",
    ),
    "mujoco_rollout_over_muav_trajectory_tracking": (
        "mujoco_rollout_ms",
        "muav_trajectory_tracking_ms",
    ),
    "scipy_per_eval_over_muav_plant_rhs": ("scipy_pinocchio_per_eval_us", "muav_plant_rhs_ns"),
}


def add_ratios(f):
    """The round's figures f with the RATIOS added (µs over ns counted as ×1000)."""
    for name, (a, b) in RATIOS.items():
        if a in f:
            f[name] = f[a] / f[b] * (1e3 if a.endswith("_us") else 1.0)
    return f


def round3(x):
    """x to three significant digits."""
    return float(f"{x:.3g}")


def versions():
    from importlib.metadata import version

    names = ["mujoco", "pin", "rotorpy", "scipy", "numpy"]
    return {n: version(n) for n in names} | {"python": platform.python_version()}


def machine():
    lines = pathlib.Path("/proc/cpuinfo").read_text().splitlines()
    cpu = next((l.split(":", 1)[1].strip() for l in lines if l.startswith("model name")), "")
    return {"cpu": cpu, "cores": os.cpu_count(), "load_average": os.getloadavg()[0]}


def one_round(muav, model, exe, m, sample):
    """Every side once, in turn: a dict of this round's figures."""
    q, v, t = sample
    bench = muav_bench(muav)
    f = {f"muav_bench_{n}": x for n, x in bench.items()}
    f |= {
        "muav_forward_dynamics_ns": bench["forward_dynamics_ns"],
        "muav_forward_dynamics_aba_ns": bench["forward_dynamics_aba_ns"],
        "muav_plant_rhs_ns": bench["plant_rhs_ns"],
        "muav_trajectory_tracking_ms": bench["scenario_trajectory_tracking_ms"],
        "muav_lyapunov_hold_ms": bench["lyapunov_hold_ms"],
    }
    if exe is not None:
        f["pinocchio_aba_cxx_ns"] = cxx_aba(exe, model, q, v, t)[1]
    f["pinocchio_aba_python_ns"] = python_aba_ns(model, q, v, t)
    c, py, _ = mujoco_runs(m)
    f["mujoco_rollout_ms"], f["mujoco_python_loop_ms"] = 1e3 * c, 1e3 * py
    s, nfev, _ = scipy_run(model)
    f["scipy_pinocchio_s"], f["scipy_pinocchio_per_eval_us"] = s, 1e6 * s / nfev
    f["rotorpy_hover_s"] = rotorpy_run()[0]
    return add_ratios(f)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--muav", default=str(ROOT / "target" / "release" / "muav"))
    p.add_argument("--rounds", type=int, default=5)
    p.add_argument("--no-cxx", action="store_true", help="skip the C++ Pinocchio timer")
    p.add_argument("--out", default=str(ROOT / "python" / "benchmarks" / "results" / "peers.json"))
    a = p.parse_args()
    work = pathlib.Path(tempfile.mkdtemp(prefix="muav-peers-"))
    model = paper_model()
    exe = None if a.no_cxx else build_cxx()
    checks = {"dynamics_relative_difference": check_dynamics(a.muav, model, exe, work)}
    m = mujoco_model()
    checks["mujoco_relative_difference"] = check_mujoco(m)
    _, _, p_mj = mujoco_runs(m, repeats=1)
    _, nfev, p_sp = scipy_run(model, repeats=1)
    checks["mujoco_scipy_position_difference_m"] = float(np.abs(p_mj - p_sp).max())
    assert checks["mujoco_scipy_position_difference_m"] < 1e-4, checks
    checks["scipy_evaluations"] = nfev
    checks["rotorpy_final_offset_m"] = float(np.linalg.norm(rotorpy_run()[1]))
    print(json.dumps(checks, indent=1))
    sample = to_pinocchio(*random_states(1)[0])
    start_load = os.getloadavg()[0]
    rounds = []
    for k in range(a.rounds):
        rounds.append(one_round(a.muav, model, exe, m, sample))
        shown = {n: round3(x) for n, x in rounds[-1].items() if not n.startswith("muav_bench_")}
        print(f"round {k + 1}/{a.rounds}:", json.dumps(shown), flush=True)
    ranges = {
        n: {
            "min": round3(min(r[n] for r in rounds)),
            "max": round3(max(r[n] for r in rounds)),
            "runs": [r[n] for r in rounds],
        }
        for n in rounds[0]
    }
    bench = {
        n.removeprefix("muav_bench_"): r for n, r in ranges.items() if n.startswith("muav_bench_")
    }
    figures = {n: r for n, r in ranges.items() if not n.startswith("muav_bench_")}
    out = {
        "rounds": a.rounds,
        "versions": versions(),
        "machine": machine() | {"load_average_at_start": start_load},
        "figures": figures,
        "muav_bench": bench,
        "checks": checks,
    }
    pathlib.Path(a.out).write_text(json.dumps(out, indent=1) + "\n")
    print(f"\n{'figure':<32} {'min':>10} {'max':>10}")
    for n, r in figures.items():
        print(f"{n:<32} {r['min']:>10} {r['max']:>10}")
    print(f"wrote {a.out}")
    shutil.rmtree(work)


if __name__ == "__main__":
    main()
