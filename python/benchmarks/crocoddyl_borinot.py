"""Crocoddyl and muav side by side on Crocoddyl's aerial-manipulator example (Borinot).

The problem: Borinot (example-robot-data's borinot_flying_arm_2.urdf, a hexarotor with a
two-joint arm, thrusts within 0-10 N), 33 knots of 30 ms, semi-implicit Euler; running costs
state 1e-3 (weights 0.1 base position, 10 orientation, 10 joints, 10 velocities; reference the
level hover state at the origin), control 1e-3 (u), acceleration 0.5; terminal tip
(flying_arm_2__ee) position (1, 0, 1) with weight 1e4; from the hover guess. Crocoddyl solves
it with Box-FDDP, muav with `muav optimize` on the same URDF and examples/models/borinot.toml
(integrator "euler_se3", the base stepped on SE(3) as Crocoddyl does, or --integrator euler),
stopping at Crocoddyl's Box-FDDP threshold. The solves alternate between the two sides.

Needs Crocoddyl in the running Python (pip install crocoddyl==3.2.1 pin==4.0.0
libpinocchio==4.0.0 example-robot-data) and a built muav (MUAV=path, default
target/release/muav). Prints both sides' iterations, cost, terminal tip error, time per
iteration and total time, and the cost of muav's plan evaluated by Crocoddyl.

    python python/benchmarks/crocoddyl_borinot.py [--repeats 41] [--integrator euler] [--cross]
"""

import argparse
import json
import os
import pathlib
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

os.environ.setdefault("OMP_NUM_THREADS", "1")

ROOT = pathlib.Path(__file__).resolve().parents[2]
KNOTS, DT = 33, 0.03
TARGET = np.array([1.0, 0.0, 1.0])
# muav's state: Euler angles, position, joints, then body rates, body velocity, joint rates
STATE_WEIGHTS = [10.0] * 3 + [0.1] * 3 + [10.0] * 2 + [10.0] * 8


def find_urdf():
    """example-robot-data's copy of borinot_flying_arm_2.urdf."""
    from example_robot_data.robots_loader import BorinotLoader

    path = pathlib.Path(BorinotLoader().df_path).resolve()
    if not path.exists():
        sys.exit(f"{path}: not found (pip install example-robot-data)")
    return path


def crocoddyl_problem():
    import crocoddyl
    import example_robot_data
    import pinocchio

    borinot = example_robot_data.load("borinot")
    state = crocoddyl.StateMultibody(borinot.model)
    cf, cm = 4.138394792004922e-06, 6.991478005829954e-08
    d1, d2, d3 = 0.1602147, 0.0925, 0.185
    places = [(d1, d2), (0.0, d3), (-d1, d2), (-d1, -d2), (0.0, -d3), (d1, -d2)]
    kinds = [crocoddyl.ThrusterType.CCW, crocoddyl.ThrusterType.CW] * 3
    thrusters = [
        crocoddyl.Thruster(pinocchio.SE3(np.eye(3), np.array([x, y, 0.0])), cm / cf, k, 0.0, 10.0)
        for (x, y), k in zip(places, kinds)
    ]
    actuation = crocoddyl.ActuationModelFloatingBaseThrusters(state, thrusters)
    nv, nu = state.nv, actuation.nu
    tip = state.pinocchio.getFrameId("flying_arm_2__ee")
    x_act = crocoddyl.ActivationModelWeightedQuad(
        np.array([0.1] * 3 + [10.0] * 3 + [10.0] * (nv - 6) + [10.0] * nv)
    )
    running = crocoddyl.CostModelSum(state, nu)
    running.addCost(
        "xReg",
        crocoddyl.CostModelResidual(state, x_act, crocoddyl.ResidualModelState(state, state.zero(), nu)),
        1e-3,
    )
    running.addCost(
        "uReg", crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelControl(state, nu)), 1e-3
    )
    running.addCost(
        "accReg",
        crocoddyl.CostModelResidual(state, crocoddyl.ResidualModelJointAcceleration(state, nu)),
        0.5,
    )
    terminal = crocoddyl.CostModelSum(state, nu)
    terminal.addCost(
        "tip",
        crocoddyl.CostModelResidual(
            state, crocoddyl.ResidualModelFrameTranslation(state, tip, TARGET, nu)
        ),
        1e4,
    )

    def knot(costs, dt):
        dam = crocoddyl.DifferentialActionModelFreeFwdDynamics(state, actuation, costs)
        return crocoddyl.IntegratedActionModelEuler(dam, dt)

    x0 = np.concatenate([borinot.q0, np.zeros(nv)])
    problem = crocoddyl.ShootingProblem(x0, [knot(running, DT)] * KNOTS, knot(terminal, 0.0))
    mass = sum(i.mass for i in borinot.model.inertias)
    u_hover = np.array([mass * 9.81 / 6.0] * 6 + [0.0] * (nu - 6))
    return problem, tip, u_hover


class CrocoddylSide:
    """Crocoddyl's Box-FDDP on the problem from the hover guess, one timed solve per call."""

    def __init__(self):
        self.problem, self.tip, self.u_hover = crocoddyl_problem()
        self.problem.nthreads = 1  # both sides on one core (muav evaluates the knots serially)
        self.times, self.solver = [], None

    def solve(self):
        import crocoddyl

        problem = self.problem
        solver = crocoddyl.SolverBoxFDDP(problem)
        xs = [problem.x0] * (problem.T + 1)
        us = [self.u_hover] * problem.T
        t0 = time.perf_counter()
        solver.solve(xs, us, 200, False)
        self.times.append(time.perf_counter() - t0)
        self.solver = solver

    def result(self):
        solver = self.solver
        data = self.problem.terminalData.differential.multibody.pinocchio
        err = np.linalg.norm(data.oMf[self.tip].translation - TARGET)
        return {
            "iterations": solver.iter,
            "cost": solver.cost,
            "tip_error_mm": 1e3 * err,
            **timings(self.times, solver.iter),
            "xs": [np.array(x) for x in solver.xs],
            "us": [np.array(u) for u in solver.us],
        }


def timings(times, iterations):
    """The median, fastest and slowest of the solves' times (s), whole and per iteration (ms)."""
    n = max(iterations, 1)
    return {
        "total_ms": 1e3 * statistics.median(times),
        "per_iteration_ms": 1e3 * statistics.median(times) / n,
        "total_ms_range": [1e3 * min(times), 1e3 * max(times)],
        "per_iteration_ms_range": [1e3 * min(times) / n, 1e3 * max(times) / n],
    }


def crocoddyl_evaluate(xs, us):
    """Crocoddyl's cost of the trajectory (xs, us) as given, and of the rollout of us with its
    terminal tip error (mm)."""
    problem, tip, _ = crocoddyl_problem()
    given = problem.calc(xs, us)
    rolled = problem.rollout(us)
    cost = problem.calc(rolled, us)
    data = problem.terminalData.differential.multibody.pinocchio
    err = np.linalg.norm(data.oMf[tip].translation - TARGET)
    return given, cost, 1e3 * err


def crocoddyl_warm(xs, us):
    """Crocoddyl's Box-FDDP from the given trajectory: (iterations, cost)."""
    import crocoddyl

    problem, _, _ = crocoddyl_problem()
    problem.nthreads = 1
    solver = crocoddyl.SolverBoxFDDP(problem)
    solver.solve(xs, us, 200, False)
    return solver.iter, solver.cost


def to_muav_csv(xs, us, header):
    """Crocoddyl's trajectory (quaternion base, [linear, angular] velocities) in the columns of
    muav's trajectory.csv (Euler angles, [angular, linear] velocities)."""
    import pinocchio

    lines = [",".join(header)]
    for k, x in enumerate(xs):
        rpy = pinocchio.rpy.matrixToRpy(pinocchio.Quaternion(x[3:7]).matrix())
        nj = (len(x) - 13) // 2  # nq = 7 + nj, nv = 6 + nj
        q_j, v = x[7 : 7 + nj], x[7 + nj :]
        row = [k * DT, *rpy, *x[:3], *q_j, *v[3:6], *v[:3], *v[6:]]
        if k < len(us):
            row += list(us[k])
        row += [""] * (len(header) - len(row))
        lines.append(",".join(str(v) for v in row))
    return "\n".join(lines) + "\n"


def from_muav_csv(text):
    """muav's trajectory.csv as Crocoddyl states and controls."""
    import csv

    import pinocchio

    rows = list(csv.DictReader(text.splitlines()))
    cols = list(rows[0])
    joints = [c for c in cols if c.startswith("q_")]
    rates = [c for c in cols if c.startswith("qdot_")]
    controls = [c for c in cols if c.startswith("thrust_") or c.startswith("tau_")]
    xs, us = [], []
    for row in rows:
        f = lambda c: float(row[c])  # noqa: E731
        rot = pinocchio.rpy.rpyToMatrix(f("phi"), f("theta"), f("psi"))
        q = [f("x"), f("y"), f("z"), *pinocchio.Quaternion(rot).coeffs(), *map(f, joints)]
        v = [f("u"), f("v"), f("w"), f("p"), f("q"), f("r"), *map(f, rates)]
        xs.append(np.array(q + v))
        if row[controls[0]] != "":
            us.append(np.array([f(c) for c in controls]))
    return xs, us


def muav_scenario(model_file, integrator):
    costs = [
        f'  {{ kind = "state", weight = 1e-3, weights = [{", ".join(map(str, STATE_WEIGHTS))}] }},',
        '  { kind = "control", weight = 1e-3, reference = "zero" },',
        '  { kind = "acceleration", weight = 0.5 },',
        '  { kind = "tip_position", target = [1.0, 0.0, 1.0], terminal_weight = 1e4 },',
    ]
    return "\n".join(
        [
            'name = "borinot-reach"',
            "t_end = 1.0",
            f'model_file = "{model_file}"',
            "[initial]",
            "position = [0.0, 0.0, 0.0]",
            "[references]",
            "position = [0.0, 0.0, 0.0]",
            "[controller]",
            "[optimal_control]",
            f"knots = {KNOTS}",
            f"dt = {DT}",
            f'integrator = "{integrator}"',
            "max_iterations = 200",
            "tolerance = 5e-5  # Crocoddyl's Box-FDDP stopping threshold",
            "costs = [",
            *costs,
            "]",
            "",
        ]
    )


class MuavSide:
    """`muav optimize` on the problem with `integrator`, one solve per call; with `guess`, a
    trajectory.csv text to warm start from."""

    def __init__(self, urdf, integrator, guess=None):
        self.muav = os.environ.get("MUAV", str(ROOT / "target" / "release" / "muav"))
        model = (ROOT / "examples" / "models" / "borinot.toml").read_text()
        model = model.replace('urdf = "borinot_flying_arm_2.urdf"', f'urdf = "{urdf}"')
        self.tmp = tempfile.TemporaryDirectory()
        tmp = pathlib.Path(self.tmp.name)
        (tmp / "borinot.toml").write_text(model)
        (tmp / "reach.toml").write_text(muav_scenario("borinot.toml", integrator))
        self.args = [self.muav, "optimize", "--config", str(tmp / "reach.toml")]
        self.args += ["--out", str(tmp / "out")]
        if guess is not None:
            (tmp / "guess.csv").write_text(guess)
            self.args += ["--guess", str(tmp / "guess.csv")]
        self.out = tmp / "out"
        self.runs = []

    def solve(self):
        out = subprocess.run(self.args, capture_output=True, text=True)
        if out.returncode != 0:
            sys.exit(f"muav optimize failed: {out.stderr.strip()}")
        self.runs.append(json.loads((self.out / "solution.json").read_text()))

    def result(self):
        s = self.runs[0]
        err = np.linalg.norm(np.array(s["tip_final"]) - TARGET)
        return {
            "iterations": s["iterations"],
            "cost": s["cost"],
            "tip_error_mm": 1e3 * err,
            **timings([r["solve_time_s"] for r in self.runs], s["iterations"]),
            "stop_reason": s["stop_reason"],
            "trajectory": (self.out / "trajectory.csv").read_text(),
        }


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=41, help="solves per side (median time)")
    ap.add_argument(
        "--integrator",
        default="euler_se3",
        help="muav's discretisation: euler_se3 (the base on SE(3), as Crocoddyl) or euler",
    )
    ap.add_argument(
        "--cross", action="store_true", help="also warm-start each solver from the other's plan"
    )
    ap.add_argument("--out", help="also write the figures to this JSON file")
    a = ap.parse_args()
    urdf = find_urdf()
    croc, muav = CrocoddylSide(), MuavSide(urdf, a.integrator)
    for _ in range(a.repeats):  # alternately, so that both see the same machine
        croc.solve()
        muav.solve()
    rows = {"crocoddyl": croc.result(), "muav": muav.result()}
    print(
        f"Borinot reach, {KNOTS} knots x {DT * 1e3:.0f} ms, muav integrator {a.integrator}, "
        f"median of {a.repeats} solves each, alternately"
    )
    print(f"{'':10} {'iterations':>10} {'cost':>10} {'tip error':>10} {'per iter':>10} {'total':>10}")
    for name, r in rows.items():
        print(
            f"{name:10} {r['iterations']:>10} {r['cost']:>10.4f} {r['tip_error_mm']:>7.3f} mm"
            f" {r['per_iteration_ms']:>7.3f} ms {r['total_ms']:>7.2f} ms"
        )
    c, m = rows["crocoddyl"], rows["muav"]
    print(
        f"muav / crocoddyl: cost {m['cost'] / c['cost']:.4f}, time per iteration "
        f"{m['per_iteration_ms'] / c['per_iteration_ms']:.2f}, total {m['total_ms'] / c['total_ms']:.2f}"
    )
    xs, us = from_muav_csv(m["trajectory"])
    given, rolled, err = crocoddyl_evaluate(xs, us)
    print(
        f"muav's plan in crocoddyl: cost {given:.6f} (muav {m['cost']:.6f}); its controls rolled "
        f"out in crocoddyl: cost {rolled:.6f}, tip error {err:.3f} mm"
    )
    record = {
        "integrator": a.integrator,
        "repeats": a.repeats,
        "load_average": os.getloadavg()[0],
        "sides": {n: {k: v for k, v in r.items() if k not in ("xs", "us", "trajectory")}
                  for n, r in rows.items()},
        "ratio_per_iteration": m["per_iteration_ms"] / c["per_iteration_ms"],
        "ratio_total": m["total_ms"] / c["total_ms"],
        "muav_plan_in_crocoddyl": {"cost": given, "rolled_out_cost": rolled,
                                   "rolled_out_tip_error_mm": err},
    }
    if a.cross:
        it, cost = crocoddyl_warm(xs, us)
        print(f"crocoddyl from muav's plan: {it} iterations, cost {cost:.4f}")
        header = m["trajectory"].splitlines()[0].split(",")
        w = MuavSide(urdf, a.integrator, to_muav_csv(c["xs"], c["us"], header))
        w.solve()
        w = w.result()
        print(f"muav from crocoddyl's plan: {w['iterations']} iterations, cost {w['cost']:.4f}")
        record["cross"] = {"crocoddyl_iterations": it, "crocoddyl_cost": cost,
                           "muav_iterations": w["iterations"], "muav_cost": w["cost"]}
    if a.out:
        pathlib.Path(a.out).write_text(json.dumps(record, indent=1) + "\n")
        print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
