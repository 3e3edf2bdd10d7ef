//! Order conditions of the DOP853 coefficients (Hairer I, Sec. II.2, Theorem 2.13): for
//! every rooted tree `t` with `|t| ≤ p`, `Σ_i b_i Φ_i(t) = 1 / γ(t)`, where the elementary
//! weights are `Φ_i(•) = 1` and `Φ_i([t_1, ..., t_m]) = Π_k Σ_j a_ij Φ_j(t_k)`. All 200
//! trees up to order 8 are enumerated.

use super::*;

/// The 16 × 16 matrix `A` (stage 13 is the FSAL stage `f(t + h, y1)`, its row the weights).
fn matrix() -> [[f64; 16]; 16] {
    let mut a = [[0.0; 16]; 16];
    let rows: [&[(usize, f64)]; 16] = [
        &[],
        &[(1, A21)],
        &[(1, A31), (2, A32)],
        &[(1, A41), (3, A43)],
        &[(1, A51), (3, A53), (4, A54)],
        &[(1, A61), (4, A64), (5, A65)],
        &[(1, A71), (4, A74), (5, A75), (6, A76)],
        &[(1, A81), (4, A84), (5, A85), (6, A86), (7, A87)],
        &[(1, A91), (4, A94), (5, A95), (6, A96), (7, A97), (8, A98)],
        &[
            (1, A101),
            (4, A104),
            (5, A105),
            (6, A106),
            (7, A107),
            (8, A108),
            (9, A109),
        ],
        &[
            (1, A111),
            (4, A114),
            (5, A115),
            (6, A116),
            (7, A117),
            (8, A118),
            (9, A119),
            (10, A1110),
        ],
        &[
            (1, A121),
            (4, A124),
            (5, A125),
            (6, A126),
            (7, A127),
            (8, A128),
            (9, A129),
            (10, A1210),
            (11, A1211),
        ],
        &[],
        &[
            (1, A141),
            (7, A147),
            (8, A148),
            (9, A149),
            (10, A1410),
            (11, A1411),
            (12, A1412),
            (13, A1413),
        ],
        &[
            (1, A151),
            (6, A156),
            (7, A157),
            (8, A158),
            (11, A1511),
            (12, A1512),
            (13, A1513),
            (14, A1514),
        ],
        &[
            (1, A161),
            (6, A166),
            (7, A167),
            (8, A168),
            (9, A169),
            (13, A1613),
            (14, A1614),
            (15, A1615),
        ],
    ];
    for (i, row) in rows.iter().enumerate() {
        for &(j, v) in *row {
            a[i][j - 1] = v;
        }
    }
    a[12] = weights();
    a
}

fn nodes() -> [f64; 16] {
    [
        0.0, C2, C3, C4, C5, C6, C7, C8, C9, C10, C11, 1.0, 1.0, C14, C15, C16,
    ]
}

/// The 8th-order weights `b` over the 16 stages.
fn weights() -> [f64; 16] {
    let mut b = [0.0; 16];
    for (i, v) in [
        (1, B1),
        (6, B6),
        (7, B7),
        (8, B8),
        (9, B9),
        (10, B10),
        (11, B11),
        (12, B12),
    ] {
        b[i - 1] = v;
    }
    b
}

/// A rooted tree: its order, `γ`, and elementary weights `Φ_i` for the 16 stages.
struct Tree {
    order: usize,
    gamma: f64,
    phi: [f64; 16],
}

/// Multisets of trees (non-increasing indices `< max`) of total order `remaining`.
fn forests(trees: &[Tree], remaining: usize, max: usize) -> Vec<Vec<usize>> {
    if remaining == 0 {
        return vec![vec![]];
    }
    let mut out = Vec::new();
    for i in 0..max {
        let o = trees[i].order;
        if o <= remaining {
            for mut rest in forests(trees, remaining - o, i + 1) {
                rest.push(i);
                out.push(rest);
            }
        }
    }
    out
}

/// All rooted trees up to order `p`, by order.
fn trees(p: usize) -> Vec<Tree> {
    let a = matrix();
    let mut trees = vec![Tree {
        order: 1,
        gamma: 1.0,
        phi: [1.0; 16],
    }];
    for order in 2..=p {
        let known = trees.len();
        for children in forests(&trees, order - 1, known) {
            let mut phi = [1.0; 16];
            let mut gamma = order as f64;
            for &c in &children {
                gamma *= trees[c].gamma;
                for (i, p) in phi.iter_mut().enumerate() {
                    *p *= (0..16).map(|j| a[i][j] * trees[c].phi[j]).sum::<f64>();
                }
            }
            trees.push(Tree { order, gamma, phi });
        }
    }
    trees
}

/// Largest defect `|Σ w_i Φ_i(t) − scale(|t|) / γ(t)|` over the trees of order `≤ p`.
fn defect(w: &[f64; 16], p: usize, scale: impl Fn(usize) -> f64) -> f64 {
    trees(p)
        .iter()
        .filter(|t| t.order <= p)
        .map(|t| {
            let s: f64 = (0..16).map(|i| w[i] * t.phi[i]).sum();
            (s - scale(t.order) / t.gamma).abs()
        })
        .fold(0.0, f64::max)
}

#[test]
fn there_are_200_trees_up_to_order_8() {
    let counts: Vec<usize> = (1..=8)
        .map(|p| trees(8).iter().filter(|t| t.order == p).count())
        .collect();
    assert_eq!(counts, [1, 1, 2, 4, 9, 20, 48, 115]);
}

#[test]
fn row_sums_equal_nodes() {
    let (a, c) = (matrix(), nodes());
    for i in 0..16 {
        let s: f64 = a[i].iter().sum();
        assert!((s - c[i]).abs() < 1e-14, "row {}: {s} vs {}", i + 1, c[i]);
    }
}

#[test]
fn weights_are_of_order_8_and_not_9() {
    let b = weights();
    assert!((b.iter().sum::<f64>() - 1.0).abs() < 1e-15);
    let d = defect(&b, 8, |_| 1.0);
    assert!(d < 1e-13, "order-8 defect {d:e}");
    // The quadrature condition of order 9 fails: the method is exactly of order 8.
    let c = nodes();
    let q9: f64 = (0..16).map(|i| b[i] * c[i].powi(8)).sum();
    assert!((q9 - 1.0 / 9.0).abs() > 1e-8, "{q9}");
}

#[test]
fn error_weights_give_orders_5_and_3() {
    let b = weights();
    let mut b5 = b;
    for (i, e) in [
        (1, ER1),
        (6, ER6),
        (7, ER7),
        (8, ER8),
        (9, ER9),
        (10, ER10),
        (11, ER11),
        (12, ER12),
    ] {
        b5[i - 1] -= e;
    }
    let d5 = defect(&b5, 5, |_| 1.0);
    assert!(d5 < 1e-13, "5th-order defect {d5:e}");
    assert!(
        defect(&b5, 6, |_| 1.0) > 1e-6,
        "the embedded formula is not of order 6"
    );
    let mut b3 = [0.0; 16];
    b3[0] = BHH1;
    b3[8] = BHH2;
    b3[11] = BHH3;
    let d3 = defect(&b3, 3, |_| 1.0);
    assert!(d3 < 1e-14, "3rd-order defect {d3:e}");
    assert!(defect(&b3, 4, |_| 1.0) > 1e-6);
}

/// The continuous weights of `contd8` (see [`crate::ode::dense`]) at `θ`:
/// `u(θ) = y0 + h Σ_i b_i(θ) k_i` with `b(θ) = θ w2 + θ θ1 w3 + θ² θ1 w4 + θ² θ1² w5 + ...`.
fn dense_weights(theta: f64) -> [f64; 16] {
    let b = weights();
    let mut e1 = [0.0; 16];
    e1[0] = 1.0;
    let mut e13 = [0.0; 16];
    e13[12] = 1.0;
    let w2 = b;
    let w3: [f64; 16] = std::array::from_fn(|i| e1[i] - w2[i]);
    let w4: [f64; 16] = std::array::from_fn(|i| w2[i] - e13[i] - w3[i]);
    let spread = |d: &[f64; 12]| {
        let mut w = [0.0; 16];
        w[0] = d[0];
        w[5..16].copy_from_slice(&d[1..]);
        w
    };
    let ws = [
        w2,
        w3,
        w4,
        spread(&D4),
        spread(&D5),
        spread(&D6),
        spread(&D7),
    ];
    let th1 = 1.0 - theta;
    let mut out = [0.0; 16];
    let mut p = theta;
    for (j, w) in ws.iter().enumerate() {
        for i in 0..16 {
            out[i] += p * w[i];
        }
        p *= if j % 2 == 0 { th1 } else { theta };
    }
    out
}

#[test]
fn dense_output_is_of_order_7() {
    for theta in [0.1, 0.35, 0.5, 0.8, 1.0] {
        let w = dense_weights(theta);
        let d = defect(&w, 7, |q| theta.powi(q as i32));
        assert!(d < 1e-12, "θ = {theta}: order-7 defect {d:e}");
    }
    // ... and exactly 7: the order-8 conditions fail inside the step.
    let w = dense_weights(0.5);
    assert!(defect(&w, 8, |q| 0.5f64.powi(q as i32)) > 1e-9);
}
