//! A Box-FDDP solve allocates nothing once the solver exists: a counting global allocator
//! sees no allocation on this thread during a second solve (from a fresh initial guess, with
//! the control bounds active), derivatives, backward passes and line searches included.

#[path = "suite/ocp_systems.rs"]
mod ocp_systems;

use muav::optimal_control::*;
use nalgebra::DVector;
use ocp_systems::{PlanarQuadrotor, TipPosition};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

struct Counting;

thread_local! {
    static ARMED: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<usize> = const { Cell::new(0) };
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if ARMED.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if ARMED.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn costs(sys: &PlanarQuadrotor) -> CostModel<PlanarQuadrotor> {
    let x0 = sys.hover(0.0, 0.0);
    CostModel::new(vec![
        CostTerm::new(StateResidual::new(sys, x0).unwrap(), 1e-3),
        CostTerm::new(
            ControlResidual::new(sys, vec![sys.hover_thrust(); 2]).unwrap(),
            1e-3,
        ),
        CostTerm::new(AccelerationResidual::new(sys), 0.05),
        CostTerm::new(
            TipPosition {
                length: 0.3,
                target: [0.6, 0.8],
            },
            0.0,
        )
        .terminal(1e4),
    ])
    .unwrap()
}

#[test]
fn box_fddp_solve_does_not_allocate() {
    let mut sys = PlanarQuadrotor::new(Some(0.05));
    sys.max_thrust = 6.0;
    let x0 = sys.hover(0.0, 0.0);
    let hover = sys.hover_thrust();
    for integrator in [Integrator::Euler, Integrator::Rk4] {
        let p = ShootingProblem::new(sys.clone(), x0.clone(), 30, 0.03, integrator, costs(&sys))
            .unwrap();
        let mut solver = BoxFddp::new(p, FddpOptions::default());
        let xs = vec![DVector::from_vec(x0.clone()); 31];
        let us = vec![DVector::from_element(2, hover); 30];
        solver.set_initial_guess(&xs, &us).unwrap();
        let first = solver.solve().unwrap(); // warm-up: sizes the history
        solver.set_initial_guess(&xs, &us).unwrap();
        ARMED.with(|a| a.set(true));
        let report = solver.solve().unwrap();
        ARMED.with(|a| a.set(false));
        let count = COUNT.with(Cell::get);
        assert_eq!(report.stop_reason, StopReason::Converged);
        assert_eq!(report.iterations, first.iterations);
        assert!(solver.us().iter().any(|u| u.iter().any(|&f| f == 6.0)));
        assert_eq!(
            count, 0,
            "{count} allocations in {} iterations",
            report.iterations
        );
    }
}
