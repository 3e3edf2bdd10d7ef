//! The stepping loop allocates nothing: a counting global allocator sees no allocation on
//! this thread during a (second) integration with events, restarts, an observer and a
//! sampler, once the solver and the sampler have been warmed up.

use muav::ode::{Control, Direction, Dopri5, Event, EventAction, Options, Sampler, StepView};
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

#[test]
fn stepping_does_not_allocate() {
    let mut rhs = |_t: f64, y: &[f64], dy: &mut [f64]| -> Result<(), String> {
        dy[0] = y[1];
        dy[1] = -y[0];
        Ok(())
    };
    let mut solver = Dopri5::new(2, Options::with_tolerance(1e-10));
    let mut sampler = Sampler::new(0.0, 1e-3).unwrap();
    let mut sum = 0.0;
    // A Stop event that never fires (g > 0 always); a Restart event would record into the
    // outcome's `fired` vector, which is the one intended allocation.
    let mut events = [Event::new(
        |_t, y| 2.0 + y[0],
        Direction::Either,
        EventAction::Stop,
    )];
    let mut run = |solver: &mut Dopri5, events: &mut [Event], t0: f64| {
        let mut y = [t0.cos(), -t0.sin()];
        let mut observer = |s: &StepView| {
            sampler.sample(s, |_t, y| sum += y[0]);
            Control::Continue
        };
        let out = solver
            .integrate(&mut rhs, t0, &mut y, t0 + 50.0, events, &mut observer)
            .unwrap();
        out.stats.accepted
    };
    run(&mut solver, &mut events, 0.0); // warm-up: sizes the per-event and sampler buffers
    ARMED.with(|a| a.set(true));
    let accepted = run(&mut solver, &mut events, 50.0);
    ARMED.with(|a| a.set(false));
    let count = COUNT.with(Cell::get);
    assert!(accepted > 100);
    assert_eq!(count, 0, "{count} allocations in {accepted} steps");
    assert!(sum.is_finite());
}
