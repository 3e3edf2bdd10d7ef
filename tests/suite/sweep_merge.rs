//! Merging shard tables: cells in any order come out row-major, and a grid size in the
//! metadata that the rows cannot fill is a clear error, however large the claimed size.

use muav::analysis::sweep::{merge_files, merge_shards};
use muav::error::Error;
use std::path::PathBuf;

/// A row `i, j, x, y, λ1` of a sweep table.
fn row(i: usize, j: usize) -> Vec<Option<f64>> {
    vec![
        Some(i as f64),
        Some(j as f64),
        Some(i as f64 * 0.5),
        Some(j as f64 * 2.0),
        Some(-0.1 * (i + j) as f64),
    ]
}

fn input_message(e: Error) -> String {
    match e {
        e @ Error::Input { .. } => e.to_string(),
        other => panic!("expected an input error, got {other:?}"),
    }
}

#[test]
fn cells_in_any_order_merge_row_major() {
    let rows = vec![
        row(1, 1),
        row(0, 0),
        row(2, 0),
        row(0, 1),
        row(1, 0),
        row(2, 1),
    ];
    let merged = merge_shards(&rows, 3, 2).unwrap();
    let order: Vec<_> = merged.iter().map(|r| (r[0], r[1])).collect();
    let expected: Vec<_> = (0..2)
        .flat_map(|j| (0..3).map(move |i| (Some(i as f64), Some(j as f64))))
        .collect();
    assert_eq!(order, expected);
}

#[test]
fn missing_and_duplicate_cells_are_named() {
    let m = input_message(merge_shards(&[row(0, 0), row(2, 0), row(1, 1)], 3, 2).unwrap_err());
    assert!(m.contains("cell (1, 0) is missing"), "{m}");
    let m = input_message(merge_shards(&[row(0, 0), row(1, 0)], 2, 2).unwrap_err());
    assert!(m.contains("cell (0, 1) is missing"), "{m}");
    let m = input_message(merge_shards(&[row(0, 0), row(0, 0)], 2, 2).unwrap_err());
    assert!(m.contains("appears twice"), "{m}");
    let m = input_message(merge_shards(&[row(0, 3)], 2, 2).unwrap_err());
    assert!(m.contains("outside the 2×2 grid"), "{m}");
}

/// A grid size far beyond memory (or beyond `usize` when multiplied) is reported as a
/// missing cell instead of being allocated.
#[test]
fn a_huge_grid_size_is_an_error_not_an_allocation() {
    let rows = [row(0, 0), row(1, 0)];
    for (nx, ny) in [(1_000_000_000, 1_000_000_000), (usize::MAX, usize::MAX)] {
        let m = input_message(merge_shards(&rows, nx, ny).unwrap_err());
        assert!(m.contains("cell (2, 0) is missing"), "{m}");
    }
}

/// The same through shard files whose metadata claims a billion cells per axis.
#[test]
fn shard_metadata_claiming_a_huge_grid_is_an_input_error() {
    let dir = std::env::temp_dir().join(format!("muav-merge-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let csv: PathBuf = dir.join("sweep_shard_0_of_1.csv");
    std::fs::write(
        &csv,
        "i,j,amplitude,angular_frequency,lambda1,lost_control_s\n0,0,0,0.5,-0.26,\n1,0,1,0.5,-0.25,\n",
    )
    .unwrap();
    let axis = |name: &str| {
        format!(r#"{{"count": 1000000000, "min": 0.0, "max": 1.0, "name": "{name}"}}"#)
    };
    std::fs::write(
        csv.with_extension("json"),
        format!(
            r#"{{"complete": true, "x": {}, "y": {}}}"#,
            axis("amplitude"),
            axis("angular_frequency")
        ),
    )
    .unwrap();
    let m = input_message(merge_files(&[csv]).unwrap_err());
    assert!(m.contains("cell (2, 0) is missing"), "{m}");
    let _ = std::fs::remove_dir_all(&dir);
}
