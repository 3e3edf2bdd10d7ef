//! The specialised code paths (coordinate-axis joints with and without placements, the
//! floating-base block solve of M with the base's centre of mass off the origin, the AD
//! Jacobian through inverse dynamics) against the general algorithms and finite differences.

#![allow(clippy::needless_range_loop)]

use crate::common::{Rng, random_state};
use muav::dynamics::*;
use muav::model::{Body, Frame, Joint, JointKind, Link, Model};
use muav::spatial::{Transform, Vec3, euler_zyx};

/// Paper model with an off-centre, rotated base inertia and a branched arm of coordinate-axis
/// joints: pure (identity placement), translated, and rotated placements, plus one prismatic.
fn coordinate_axis_tree(rng: &mut Rng) -> Model {
    let mut m = Model::paper();
    m.base.com = Vec3::new(0.02, -0.01, 0.03);
    m.base.inertia = rng.inertia();
    let joints = [
        (
            0,
            JointKind::Revolute,
            Vec3::new(0.0, -1.0, 0.0),
            Transform::identity(),
        ),
        (
            1,
            JointKind::Revolute,
            Vec3::new(1.0, 0.0, 0.0),
            Transform::new(euler_zyx(0.0, 0.0, 0.0), Vec3::new(0.0, 0.0, -0.2)),
        ),
        (
            1,
            JointKind::Revolute,
            Vec3::new(0.0, 0.0, -1.0),
            Transform::from_pose(euler_zyx(0.3, -0.2, 0.5), Vec3::new(0.05, 0.0, -0.1)),
        ),
        (
            0,
            JointKind::Prismatic,
            Vec3::new(0.0, 0.0, 1.0),
            Transform::identity(),
        ),
        (
            3,
            JointKind::Revolute,
            Vec3::new(0.0, 1.0, 0.0),
            Transform::identity(),
        ),
    ];
    m.links = joints
        .into_iter()
        .enumerate()
        .map(|(k, (parent, kind, axis, placement))| Link {
            parent,
            joint: Joint {
                name: format!("j{k}"),
                kind,
                axis,
                placement,
                limits: Default::default(),
            },
            body: Body {
                name: format!("b{k}"),
                mass: rng.range(0.05, 0.3),
                com: rng.vec3(0.1),
                inertia: rng.inertia(),
            },
        })
        .collect();
    m.frames = vec![Frame {
        name: "tip".into(),
        body: 2,
        position: Vec3::new(0.0, 0.0, -0.1),
    }];
    m
}

#[test]
fn block_solve_and_coordinate_joints_agree_with_aba_and_the_mass_matrix() {
    let mut rng = Rng(23);
    let m = coordinate_axis_tree(&mut rng);
    let nv = m.nv();
    let mut ws = Workspace::<f64>::new(&m);
    for _ in 0..10 {
        let x = random_state(&mut rng, &m);
        let (q, nu) = x.split_at(nv);
        let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
        forward_dynamics_crba(&m, &mut ws, q, nu, &tau).unwrap();
        let a = ws.nudot.clone();
        // M a + h = τ with the M and h the solve used
        for r in 0..nv {
            let ma: f64 = (0..nv).map(|c| ws.mass[r * nv + c] * a[c]).sum();
            assert!((ma + ws.bias[r] - tau[r]).abs() < 1e-11, "row {r}");
        }
        aba(&m, &mut ws, q, nu, &tau).unwrap();
        for k in 0..nv {
            assert!(
                (ws.nudot[k] - a[k]).abs() < 1e-10 * (1.0 + a[k].abs()),
                "{k}"
            );
        }
        // RNEA inverts it, and its columns rebuild CRBA's mass matrix
        let mass = ws.mass.clone();
        let zero = vec![0.0; nv];
        let (mut g, mut col) = (vec![0.0; nv], vec![0.0; nv]);
        rnea(&m, &mut ws, q, &zero, &zero, &mut g);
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
        let mut back = vec![0.0; nv];
        rnea(&m, &mut ws, q, nu, &a, &mut back);
        for k in 0..nv {
            assert!((back[k] - tau[k]).abs() < 1e-11);
        }
    }
}

#[test]
fn ad_jacobian_on_coordinate_axis_tree_matches_finite_differences() {
    let mut rng = Rng(29);
    let m = coordinate_axis_tree(&mut rng);
    let nv = m.nv();
    let n = m.n_state();
    let mut ad = StateJacobian::<6>::new(&m);
    let mut ws = Workspace::<f64>::new(&m);
    let x = random_state(&mut rng, &m);
    let tau: Vec<f64> = (0..nv).map(|_| rng.range(-1.0, 1.0)).collect();
    let (mut f, mut f0) = (vec![0.0; n], vec![0.0; n]);
    let (mut ja, mut jf) = (vec![0.0; n * n], vec![0.0; n * n]);
    ad.compute(&m, &x, &tau, &mut f, &mut ja).unwrap();
    state_jacobian_fd(&m, &mut ws, &x, &tau, &mut jf).unwrap();
    state_derivative(&m, &mut ws, &x, &tau, &mut f0).unwrap();
    for k in 0..n {
        assert!((f[k] - f0[k]).abs() < 1e-12 * (1.0 + f0[k].abs()));
    }
    for k in 0..n * n {
        assert!(
            (ja[k] - jf[k]).abs() < 1e-5 * (1.0 + ja[k].abs()),
            "entry {k}: {} vs {}",
            ja[k],
            jf[k]
        );
    }
}

#[test]
fn non_positive_definite_mass_is_an_error() {
    let mut m = Model::paper();
    m.base.mass = 0.0;
    m.links[0].body.mass = 0.0;
    let nv = m.nv();
    let mut ws = Workspace::<f64>::new(&m);
    let x = vec![0.1; 2 * nv];
    let tau = vec![0.0; nv];
    assert!(forward_dynamics(&m, &mut ws, &x[..nv], &x[nv..], &tau).is_err());
}

#[test]
fn fused_mass_and_bias_sweep_equals_crba_and_rnea_apart() {
    // forward_dynamics_crba builds M and h in one backward sweep; crba, nonlinear_effects and
    // rnea at zero acceleration compute them by separate passes
    let mut rng = Rng(41);
    let mut models = vec![Model::paper(), coordinate_axis_tree(&mut rng)];
    models.extend([2, 4].map(|n| crate::common::random_tree(&mut rng, n)));
    for m in models {
        let nv = m.nv();
        let mut ws = Workspace::<f64>::new(&m);
        let mut apart = Workspace::<f64>::new(&m);
        for _ in 0..5 {
            let x = random_state(&mut rng, &m);
            let (q, nu) = x.split_at(nv);
            let tau: Vec<f64> = (0..nv).map(|_| rng.range(-2.0, 2.0)).collect();
            forward_dynamics_crba(&m, &mut ws, q, nu, &tau).unwrap();
            crba(&m, &mut apart, q);
            nonlinear_effects(&m, &mut apart, q, nu);
            let zero = vec![0.0; nv];
            let mut h = vec![0.0; nv];
            rnea(&m, &mut apart, q, nu, &zero, &mut h);
            let scale = 1.0 + h.iter().fold(0.0f64, |s, v| s.max(v.abs()));
            for r in 0..nv {
                assert!((ws.bias[r] - apart.bias[r]).abs() < 1e-13 * scale, "h[{r}]");
                assert!((ws.bias[r] - h[r]).abs() < 1e-13 * scale, "h[{r}] vs rnea");
                for c in 0..nv {
                    let (a, b) = (ws.mass[r * nv + c], apart.mass[r * nv + c]);
                    assert!((a - b).abs() < 1e-14, "M[{r},{c}]");
                }
            }
        }
    }
}
