//! The Dormand–Prince 5(4) Butcher tableau (Dormand & Prince 1980), its embedded error
//! weights and Shampine's (1986) dense-output weights, as tabulated in Hairer, Nørsett &
//! Wanner, *Solving ODEs I*, Table II.5.2 (p. 178) and eq. (II.6.12).
//!
//! The method is FSAL ("first same as last"): row 7 of `A` equals the fifth-order weights
//! `b`, so stage 7 is evaluated at the new solution and serves as stage 1 of the next step.

/// Nodes `c_i` (stage times are `t + c_i h`); `c_1 = 0`, `c_6 = c_7 = 1`.
pub const C2: f64 = 0.2;
/// Node `c_3`.
pub const C3: f64 = 0.3;
/// Node `c_4`.
pub const C4: f64 = 0.8;
/// Node `c_5`.
pub const C5: f64 = 8.0 / 9.0;

/// Coupling coefficient `a_21`.
pub const A21: f64 = 0.2;
/// Coupling coefficient `a_31`.
pub const A31: f64 = 3.0 / 40.0;
/// Coupling coefficient `a_32`.
pub const A32: f64 = 9.0 / 40.0;
/// Coupling coefficient `a_41`.
pub const A41: f64 = 44.0 / 45.0;
/// Coupling coefficient `a_42`.
pub const A42: f64 = -56.0 / 15.0;
/// Coupling coefficient `a_43`.
pub const A43: f64 = 32.0 / 9.0;
/// Coupling coefficient `a_51`.
pub const A51: f64 = 19372.0 / 6561.0;
/// Coupling coefficient `a_52`.
pub const A52: f64 = -25360.0 / 2187.0;
/// Coupling coefficient `a_53`.
pub const A53: f64 = 64448.0 / 6561.0;
/// Coupling coefficient `a_54`.
pub const A54: f64 = -212.0 / 729.0;
/// Coupling coefficient `a_61`.
pub const A61: f64 = 9017.0 / 3168.0;
/// Coupling coefficient `a_62`.
pub const A62: f64 = -355.0 / 33.0;
/// Coupling coefficient `a_63`.
pub const A63: f64 = 46732.0 / 5247.0;
/// Coupling coefficient `a_64`.
pub const A64: f64 = 49.0 / 176.0;
/// Coupling coefficient `a_65`.
pub const A65: f64 = -5103.0 / 18656.0;
/// Fifth-order weight `b_1 = a_71` (FSAL row); `b_2 = a_72 = 0`.
pub const A71: f64 = 35.0 / 384.0;
/// Fifth-order weight `b_3 = a_73`.
pub const A73: f64 = 500.0 / 1113.0;
/// Fifth-order weight `b_4 = a_74`.
pub const A74: f64 = 125.0 / 192.0;
/// Fifth-order weight `b_5 = a_75`.
pub const A75: f64 = -2187.0 / 6784.0;
/// Fifth-order weight `b_6 = a_76`; `b_7 = 0`.
pub const A76: f64 = 11.0 / 84.0;

/// Error weight `e_1 = b_1 - b̂_1` (difference of the fifth- and fourth-order weights).
pub const E1: f64 = 71.0 / 57600.0;
/// Error weight `e_3`; `e_2 = 0`.
pub const E3: f64 = -71.0 / 16695.0;
/// Error weight `e_4`.
pub const E4: f64 = 71.0 / 1920.0;
/// Error weight `e_5`.
pub const E5: f64 = -17253.0 / 339200.0;
/// Error weight `e_6`.
pub const E6: f64 = 22.0 / 525.0;
/// Error weight `e_7`.
pub const E7: f64 = -1.0 / 40.0;

/// Dense-output weight `d_1` of Shampine's continuous extension (fifth coefficient of the
/// `contd5` interpolant).
pub const D1: f64 = -12715105075.0 / 11282082432.0;
/// Dense-output weight `d_3`; `d_2 = 0`.
pub const D3: f64 = 87487479700.0 / 32700410799.0;
/// Dense-output weight `d_4`.
pub const D4: f64 = -10690763975.0 / 1880347072.0;
/// Dense-output weight `d_5`.
pub const D5: f64 = 701980252875.0 / 199316789632.0;
/// Dense-output weight `d_6`.
pub const D6: f64 = -1453857185.0 / 822651844.0;
/// Dense-output weight `d_7`.
pub const D7: f64 = 69997945.0 / 29380423.0;

#[cfg(test)]
mod tests {
    use super::*;

    /// Row sums of `A` equal the nodes (consistency, Hairer I eq. (II.1.9)).
    #[test]
    fn row_sums_equal_nodes() {
        assert!((A21 - C2).abs() < 1e-15);
        assert!((A31 + A32 - C3).abs() < 1e-15);
        assert!((A41 + A42 + A43 - C4).abs() < 1e-14);
        assert!((A51 + A52 + A53 + A54 - C5).abs() < 1e-13);
        assert!((A61 + A62 + A63 + A64 + A65 - 1.0).abs() < 1e-13);
        assert!((A71 + A73 + A74 + A75 + A76 - 1.0).abs() < 1e-15);
    }

    /// The fifth-order weights satisfy the quadrature conditions sum b_i c_i^(q-1) = 1/q up to q = 5.
    #[test]
    fn quadrature_conditions() {
        let b = [A71, 0.0, A73, A74, A75, A76, 0.0];
        let c = [0.0, C2, C3, C4, C5, 1.0, 1.0];
        for q in 1..=5 {
            let s: f64 = b.iter().zip(c).map(|(b, c)| b * c.powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "q = {q}: {s}");
        }
    }

    /// Error weights sum to zero (both embedded formulas are consistent), and the
    /// fourth-order formula b̂ = b - e satisfies the quadrature conditions up to q = 4.
    #[test]
    fn embedded_formula_is_fourth_order() {
        let e = [E1, 0.0, E3, E4, E5, E6, E7];
        assert!(e.iter().sum::<f64>().abs() < 1e-16);
        let b = [A71, 0.0, A73, A74, A75, A76, 0.0];
        let c = [0.0, C2, C3, C4, C5, 1.0, 1.0];
        for q in 1..=4 {
            let s: f64 = (0..7).map(|i| (b[i] - e[i]) * c[i].powi(q - 1)).sum();
            assert!((s - 1.0 / q as f64).abs() < 1e-14, "q = {q}: {s}");
        }
        // ... and not the fifth (otherwise the error estimate would vanish).
        let s: f64 = (0..7).map(|i| (b[i] - e[i]) * c[i].powi(4)).sum();
        assert!((s - 0.2).abs() > 1e-6);
    }

    /// The dense weights sum to zero: the fifth interpolation coefficient vanishes for
    /// y' = const.
    #[test]
    fn dense_weights_sum_to_zero() {
        let s = D1 + D3 + D4 + D5 + D6 + D7;
        assert!(s.abs() < 1e-14, "{s}");
    }
}
