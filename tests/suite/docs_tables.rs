//! The file formats' tables in docs/file-formats.md against the program: every column the
//! built-in scenarios write is in the `timeseries.csv` table, in the table's order, and every
//! key of their `summary.json` is in the `summary.json` table.

use muav::scenario::{builtin, builtin_names, simulate, timeseries_columns};

/// The names in the first cell of each row of the table under the heading `heading` of
/// docs/file-formats.md, one list per row (the backticked words of the cell).
fn table_names(heading: &str) -> Vec<Vec<String>> {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/docs/file-formats.md");
    let text = std::fs::read_to_string(path).unwrap();
    let start = text
        .find(&format!("\n## {heading}\n"))
        .unwrap_or_else(|| panic!("no section {heading}"));
    let rows = text[start..]
        .lines()
        .skip_while(|l| !l.starts_with('|'))
        .take_while(|l| l.starts_with('|'))
        .skip(2);
    rows.map(|row| {
        let cell = row.split('|').nth(1).unwrap_or("");
        cell.split('`')
            .skip(1)
            .step_by(2)
            .flat_map(|code| code.split([' ', ',']))
            .filter(|w| !w.is_empty())
            .map(str::to_string)
            .collect()
    })
    .collect()
}

/// Whether column `name` is written by the table's entry `entry`: a name, a numbered range
/// `thrust_1…thrust_N`, or a name with a `<joint>` placeholder for one of `joints`.
fn entry_matches(entry: &str, name: &str, joints: &[String]) -> bool {
    if let Some((first, _)) = entry.split_once('…') {
        let prefix = first.trim_end_matches(|c: char| c.is_ascii_digit());
        return name
            .strip_prefix(prefix)
            .is_some_and(|n| !n.is_empty() && n.chars().all(|c| c.is_ascii_digit()));
    }
    if entry.contains("<joint>") {
        return joints.iter().any(|j| entry.replace("<joint>", j) == name);
    }
    entry == name
}

#[test]
fn every_column_of_the_built_ins_is_in_the_table_in_order() {
    let rows = table_names("`timeseries.csv`");
    assert!(rows.len() > 10, "{rows:?}");
    for scenario in builtin_names() {
        let sc = builtin(scenario).unwrap();
        let sys = sc.closed_loop(None).unwrap();
        let model = sys.model();
        let joints: Vec<String> = (0..model.n_joints())
            .map(|k| {
                model
                    .joint_label(k, "", "")
                    .trim_start_matches('_')
                    .to_string()
            })
            .collect();
        let mut last = 0;
        for name in timeseries_columns(&sys) {
            let row = rows
                .iter()
                .position(|r| r.iter().any(|e| entry_matches(e, &name, &joints)))
                .unwrap_or_else(|| panic!("{scenario}: column {name} is not in the table"));
            assert!(
                row >= last,
                "{scenario}: column {name} out of the table's order"
            );
            last = row;
        }
    }
}

#[test]
fn every_summary_key_of_the_built_ins_is_in_the_table() {
    let documented: Vec<String> = table_names("`summary.json`").concat();
    for scenario in builtin_names() {
        let mut sc = builtin(scenario).unwrap();
        if sc.optimal_control.is_some() {
            continue;
        }
        sc.t_end = sc.t_end.min(0.5);
        let run = simulate(&sc, None, None).unwrap();
        let json = serde_json::to_value(&run.summary).unwrap();
        for key in json.as_object().unwrap().keys() {
            assert!(
                documented.contains(key),
                "{scenario}: summary key {key} is not in the table"
            );
        }
    }
}
