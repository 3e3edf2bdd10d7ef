//! Cross-checks between the dynamics algorithms on the paper model and random branched trees:
//! ABA vs CRBA + Cholesky, CRBA vs the mass matrix rebuilt from RNEA columns, RNEA inverting
//! forward dynamics, kinetic energy, frame Jacobian vs finite differences, AD vs FD.

use crate::common::{Rng, random_state, random_tree};
use muav::dynamics::*;
use muav::model::Model;
use muav::spatial::Vec3;

fn models() -> Vec<Model> {
    let mut rng = Rng(0x9e3779b97f4a7c15);
    let mut v = vec![Model::paper()];
    for n in [1, 2, 3, 5, 8] {
        v.push(random_tree(&mut rng, n));
    }
    v
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn aba_equals_crba_cholesky() {
    let mut rng = Rng(7);
    for m in models() {
        let mut ws = Workspace::<f64>::new(&m);
        let nv = m.nv();
        for _ in 0..20 {
            let x = random_state(&mut rng, &m);
            let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
            aba(&m, &mut ws, &x[..nv], &x[nv..], &tau).unwrap();
            let a = ws.nudot.clone();
            forward_dynamics_crba(&m, &mut ws, &x[..nv], &x[nv..], &tau).unwrap();
            let d = max_abs_diff(&a, &ws.nudot);
            assert!(
                d < 1e-10 * (1.0 + a.iter().fold(0.0f64, |s, v| s.max(v.abs()))),
                "{d}"
            );
        }
    }
}

#[test]
fn crba_equals_mass_matrix_from_rnea_columns_and_rnea_inverts_forward_dynamics() {
    let mut rng = Rng(11);
    for m in models() {
        let mut ws = Workspace::<f64>::new(&m);
        let nv = m.nv();
        let x = random_state(&mut rng, &m);
        let (q, nu) = x.split_at(nv);
        crba(&m, &mut ws, q);
        let mass = ws.mass.clone();
        let zero = vec![0.0; nv];
        let mut g = vec![0.0; nv];
        rnea(&m, &mut ws, q, &zero, &zero, &mut g);
        let mut col = vec![0.0; nv];
        for k in 0..nv {
            let mut e = zero.clone();
            e[k] = 1.0;
            rnea(&m, &mut ws, q, &zero, &e, &mut col);
            for r in 0..nv {
                assert!(
                    (col[r] - g[r] - mass[r * nv + k]).abs() < 1e-12,
                    "M[{r},{k}]"
                );
            }
        }
        // symmetry and positive kinetic energy
        for r in 0..nv {
            for c in 0..nv {
                assert!((mass[r * nv + c] - mass[c * nv + r]).abs() < 1e-14);
            }
        }
        // RNEA(FD(tau)) = tau
        let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
        forward_dynamics(&m, &mut ws, q, nu, &tau).unwrap();
        let acc = ws.nudot.clone();
        let mut back = vec![0.0; nv];
        rnea(&m, &mut ws, q, nu, &acc, &mut back);
        assert!(max_abs_diff(&back, &tau) < 1e-11);
    }
}

#[test]
fn kinetic_energy_from_mass_matrix_equals_sum_over_bodies() {
    let mut rng = Rng(13);
    for m in models() {
        let mut ws = Workspace::<f64>::new(&m);
        let nv = m.nv();
        let x = random_state(&mut rng, &m);
        let (q, nu) = x.split_at(nv);
        crba(&m, &mut ws, q);
        velocities(&m, &mut ws, nu);
        let mut e_m = 0.0;
        for r in 0..nv {
            for c in 0..nv {
                e_m += 0.5 * nu[r] * ws.mass[r * nv + c] * nu[c];
            }
        }
        let mut e_b = 0.0;
        for i in 0..m.n_bodies() {
            let inertia = if i == 0 {
                m.base.spatial_inertia()
            } else {
                m.links[i - 1].body.spatial_inertia()
            };
            let v = ws.twist(i);
            e_b += 0.5 * v.dot(&inertia.mul_motion(&v));
        }
        assert!((e_m - e_b).abs() < 1e-12 * (1.0 + e_b), "{e_m} vs {e_b}");
    }
}

#[test]
fn frame_jacobian_matches_finite_differences_of_position_and_velocity() {
    let mut rng = Rng(17);
    for m in models() {
        let mut ws = Workspace::<f64>::new(&m);
        let nv = m.nv();
        let x = random_state(&mut rng, &m);
        let (q, nu) = x.split_at(nv);
        joint_transforms(&m, &mut ws, q);
        velocities(&m, &mut ws, nu);
        let mut jac = vec![0.0; 6 * nv];
        frame_jacobian(&m, &ws, 0, &mut jac);
        let v = frame_velocity(&m, &ws, 0);
        // J_lin ν equals the frame velocity
        for k in 0..3 {
            let jv: f64 = (0..nv).map(|c| jac[(k + 3) * nv + c] * nu[c]).sum();
            assert!((jv - v[k]).abs() < 1e-12);
        }
        // finite difference of the world position along q̇ = V(q) ν
        let mut vm = vec![0.0; nv * nv];
        kinematic_matrix(q, &mut vm).unwrap();
        let qdot: Vec<f64> = (0..nv)
            .map(|r| (0..nv).map(|c| vm[r * nv + c] * nu[c]).sum())
            .collect();
        let h = 1e-6;
        let pos_at = |ws: &mut Workspace<f64>, s: f64| {
            let qs: Vec<f64> = q.iter().zip(&qdot).map(|(a, b)| a + s * b).collect();
            joint_transforms(&m, ws, &qs);
            frame_position(&m, ws, &Vec3::new(qs[3], qs[4], qs[5]), 0)
        };
        let fd = (pos_at(&mut ws, h) - pos_at(&mut ws, -h)) / (2.0 * h);
        assert!((fd - v).norm() < 1e-7, "{fd} vs {v}");
    }
}

#[test]
fn ad_jacobian_equals_central_finite_differences() {
    let mut rng = Rng(19);
    let m = Model::paper();
    let nv = m.nv();
    let n = m.n_state();
    let mut ad = StateJacobian::<14>::new(&m);
    let mut ws = Workspace::<f64>::new(&m);
    for _ in 0..5 {
        let x = random_state(&mut rng, &m);
        let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
        let mut f = vec![0.0; n];
        let mut ja = vec![0.0; n * n];
        let mut jf = vec![0.0; n * n];
        ad.compute(&m, &x, &tau, &mut f, &mut ja).unwrap();
        state_jacobian_fd(&m, &mut ws, &x, &tau, &mut jf).unwrap();
        let mut f0 = vec![0.0; n];
        state_derivative(&m, &mut ws, &x, &tau, &mut f0).unwrap();
        // the value part is the f64 evaluation up to rounding order
        for (a, b) in f.iter().zip(&f0) {
            assert!((a - b).abs() <= 1e-14 * (1.0 + b.abs()), "{a} vs {b}");
        }
        for k in 0..n * n {
            assert!(
                (ja[k] - jf[k]).abs() < 1e-6 * (1.0 + ja[k].abs()),
                "entry {k}: {} vs {}",
                ja[k],
                jf[k]
            );
        }
    }
    // chunked passes (width 4) agree with the single pass
    for t in [random_tree(&mut rng, 3)] {
        let n = t.n_state();
        let x = random_state(&mut rng, &t);
        let tau = vec![0.1; t.nv()];
        let mut f = vec![0.0; n];
        let (mut j1, mut j2) = (vec![0.0; n * n], vec![0.0; n * n]);
        StateJacobian::<4>::new(&t)
            .compute(&t, &x, &tau, &mut f, &mut j1)
            .unwrap();
        StateJacobian::<18>::new(&t)
            .compute(&t, &x, &tau, &mut f, &mut j2)
            .unwrap();
        assert!(max_abs_diff(&j1, &j2) < 1e-13);
        let mut ws = Workspace::<f64>::new(&t);
        let mut jf = vec![0.0; n * n];
        state_jacobian_fd(&t, &mut ws, &x, &tau, &mut jf).unwrap();
        for k in 0..n * n {
            assert!((j1[k] - jf[k]).abs() < 1e-5 * (1.0 + j1[k].abs()));
        }
    }
}

/// The tangent passes of `rnea_derivatives` equal the dual parts of RNEA run on dual numbers,
/// one direction of `q` or `ν` at a time, on the paper model and random trees.
#[test]
fn rnea_derivatives_equal_dual_numbers_through_rnea() {
    use num_dual::Dual64;
    let mut rng = Rng(11);
    for m in models() {
        let nv = m.nv();
        let mut ws = Workspace::<f64>::new(&m);
        let mut wsd = Workspace::<Dual64>::new(&m);
        let mut tangents = RneaTangents::new(&m);
        let (mut d_q, mut d_nu) = (vec![0.0; nv * nv], vec![0.0; nv * nv]);
        for _ in 0..5 {
            let x = random_state(&mut rng, &m);
            let (q, nu) = x.split_at(nv);
            let nudot: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
            let mut tau = vec![0.0; nv];
            rnea(&m, &mut ws, q, nu, &nudot, &mut tau);
            rnea_derivatives(&m, &ws, nu, &mut tangents, &mut d_q, &mut d_nu);
            let ad = Dual64::from_re;
            let nudot_d: Vec<Dual64> = nudot.iter().map(|&v| ad(v)).collect();
            let mut tau_d = vec![Dual64::from_re(0.0); nv];
            for j in 0..2 * nv {
                let mut xd: Vec<Dual64> = x.iter().map(|&v| ad(v)).collect();
                xd[j] = xd[j].derivative();
                let (qd, nud) = xd.split_at(nv);
                rnea(&m, &mut wsd, qd, nud, &nudot_d, &mut tau_d);
                let column = if j < nv {
                    &d_q[j * nv..(j + 1) * nv]
                } else {
                    &d_nu[(j - nv) * nv..(j - nv + 1) * nv]
                };
                for (r, (t, &c)) in tau_d.iter().zip(column).enumerate() {
                    let e = t.eps;
                    assert!(
                        (e - c).abs() < 1e-11 * (1.0 + e.abs()),
                        "∂τ_{r}/∂x_{j} = {c}, dual numbers {e}"
                    );
                }
            }
        }
    }
}
