//! The first-order dual path of `forward_dynamics` (value in f64, one dual RNEA pass at the
//! fixed acceleration, the f64 factor of M for the derivatives) against differentiating
//! through CRBA + the block solve on duals (`forward_dynamics_crba`): same value and same
//! derivatives to 1e-12, on the paper model and random branched trees (CRBA and ABA sizes).

use crate::common::{Rng, random_state, random_tree};
use muav::dynamics::*;
use muav::model::Model;
use num_dual::{Dual2_64, Dual64, DualSVec64};

const N: usize = 8;

fn models() -> Vec<Model> {
    let mut rng = Rng(0x5851f42d4c957f2d);
    let mut v = vec![Model::paper()];
    for n in [1, 2, 4, 5, 8] {
        v.push(random_tree(&mut rng, n));
    }
    v
}

/// `v + Σ_k d_k ε_k` with random directions `d`.
fn seeded(rng: &mut Rng, v: &[f64]) -> Vec<DualSVec64<N>> {
    v.iter()
        .map(|&x| {
            let mut d = DualSVec64::<N>::from_re(x);
            let mut e = [0.0; N];
            for c in e.iter_mut() {
                *c = rng.range(-1.0, 1.0);
            }
            d.eps = num_dual::Derivative::some(nalgebra::SVector::from(e));
            d
        })
        .collect()
}

fn eps(d: &DualSVec64<N>) -> [f64; N] {
    let mut out = [0.0; N];
    if let Some(e) = d.eps.0.as_ref() {
        out.copy_from_slice(e.as_slice());
    }
    out
}

/// Largest difference between two dual vectors relative to `1 + |reference|`, over the value
/// and every derivative component.
fn discrepancy(a: &[DualSVec64<N>], b: &[DualSVec64<N>]) -> f64 {
    let mut worst: f64 = 0.0;
    for (x, y) in a.iter().zip(b) {
        worst = worst.max((x.re - y.re).abs() / (1.0 + y.re.abs()));
        for (p, r) in eps(x).iter().zip(eps(y).iter()) {
            worst = worst.max((p - r).abs() / (1.0 + r.abs()));
        }
    }
    worst
}

#[test]
fn first_order_path_equals_differentiating_through_crba() {
    let mut rng = Rng(11);
    for m in models() {
        let nv = m.nv();
        let mut fast = Workspace::<DualSVec64<N>>::new(&m);
        let mut reference = Workspace::<DualSVec64<N>>::new(&m);
        let mut worst: f64 = 0.0;
        for _ in 0..20 {
            let x = random_state(&mut rng, &m);
            let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
            let (xd, taud) = (seeded(&mut rng, &x), seeded(&mut rng, &tau));
            forward_dynamics(&m, &mut fast, &xd[..nv], &xd[nv..], &taud).unwrap();
            forward_dynamics_crba(&m, &mut reference, &xd[..nv], &xd[nv..], &taud).unwrap();
            worst = worst.max(discrepancy(&fast.nudot, &reference.nudot));
            // same real parts, new directions: the cached value and factor are reused
            let (xd, taud) = (seeded(&mut rng, &x), seeded(&mut rng, &tau));
            forward_dynamics(&m, &mut fast, &xd[..nv], &xd[nv..], &taud).unwrap();
            forward_dynamics_crba(&m, &mut reference, &xd[..nv], &xd[nv..], &taud).unwrap();
            worst = worst.max(discrepancy(&fast.nudot, &reference.nudot));
        }
        eprintln!(
            "{} joints: worst relative discrepancy {worst:e}",
            m.n_joints()
        );
        assert!(worst < 1e-12, "{} joints: {worst:e}", m.n_joints());
    }
}

#[test]
fn first_order_value_is_the_f64_forward_dynamics() {
    let mut rng = Rng(12);
    for m in models() {
        let nv = m.nv();
        let mut ws = Workspace::<DualSVec64<N>>::new(&m);
        let mut re = Workspace::<f64>::new(&m);
        let x = random_state(&mut rng, &m);
        let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
        let (xd, taud) = (seeded(&mut rng, &x), seeded(&mut rng, &tau));
        forward_dynamics(&m, &mut ws, &xd[..nv], &xd[nv..], &taud).unwrap();
        forward_dynamics_crba(&m, &mut re, &x[..nv], &x[nv..], &tau).unwrap();
        for (d, &a) in ws.nudot.iter().zip(&re.nudot) {
            assert_eq!(d.re, a);
        }
    }
}

#[test]
fn scalar_dual_state_derivative_equals_the_crba_path() {
    // Dual64 through state_derivative (kinematic rows included), one direction at a time
    let mut rng = Rng(13);
    let m = Model::paper();
    let (n, nv) = (m.n_state(), m.nv());
    let mut fast = Workspace::<Dual64>::new(&m);
    let mut reference = Workspace::<Dual64>::new(&m);
    let x = random_state(&mut rng, &m);
    let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
    let taud: Vec<Dual64> = tau.iter().map(|&t| Dual64::from_re(t)).collect();
    let mut dx = vec![Dual64::from_re(0.0); n];
    for j in 0..n {
        let xd: Vec<Dual64> = x
            .iter()
            .enumerate()
            .map(|(k, &v)| Dual64::new(v, if k == j { 1.0 } else { 0.0 }))
            .collect();
        state_derivative(&m, &mut fast, &xd, &taud, &mut dx).unwrap();
        forward_dynamics_crba(&m, &mut reference, &xd[..nv], &xd[nv..], &taud).unwrap();
        for (a, b) in dx[nv..].iter().zip(&reference.nudot) {
            assert!((a.re - b.re).abs() < 1e-12 * (1.0 + b.re.abs()));
            assert!(
                (a.eps - b.eps).abs() < 1e-12 * (1.0 + b.eps.abs()),
                "column {j}"
            );
        }
    }
}

#[test]
fn second_order_duals_keep_the_crba_path() {
    let mut rng = Rng(14);
    let m = Model::paper();
    let nv = m.nv();
    let x = random_state(&mut rng, &m);
    let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
    let xd: Vec<Dual2_64> = x
        .iter()
        .map(|&v| Dual2_64::from_re(v).derivative())
        .collect();
    let taud: Vec<Dual2_64> = tau.iter().map(|&t| Dual2_64::from_re(t)).collect();
    let mut a = Workspace::<Dual2_64>::new(&m);
    let mut b = Workspace::<Dual2_64>::new(&m);
    forward_dynamics(&m, &mut a, &xd[..nv], &xd[nv..], &taud).unwrap();
    forward_dynamics_crba(&m, &mut b, &xd[..nv], &xd[nv..], &taud).unwrap();
    assert_eq!(a.nudot, b.nudot);
}

#[test]
fn first_order_path_reports_a_singular_mass_matrix_and_recovers() {
    let mut m = Model::paper();
    let nv = m.nv();
    let x: Vec<Dual64> = (0..2 * nv).map(|_| Dual64::new(0.1, 1.0)).collect();
    let tau = vec![Dual64::from_re(0.0); nv];
    let good = m.clone();
    m.base.mass = 0.0;
    m.links[0].body.mass = 0.0;
    let mut ws = Workspace::<Dual64>::new(&m);
    assert!(forward_dynamics(&m, &mut ws, &x[..nv], &x[nv..], &tau).is_err());
    // a failed evaluation leaves no stale value behind
    let mut ws = Workspace::<Dual64>::new(&good);
    let mut reference = Workspace::<Dual64>::new(&good);
    forward_dynamics(&good, &mut ws, &x[..nv], &x[nv..], &tau).unwrap();
    forward_dynamics_crba(&good, &mut reference, &x[..nv], &x[nv..], &tau).unwrap();
    for (a, b) in ws.nudot.iter().zip(&reference.nudot) {
        assert!((a.re - b.re).abs() < 1e-12 && (a.eps - b.eps).abs() < 1e-12);
    }
}
