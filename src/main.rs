//! The `muav` command-line program: a thin shell over the library.
fn main() {
    for (k, v) in muav::bench::dynamics_figures() {
        println!("{k} {v:.1}");
    }
}
