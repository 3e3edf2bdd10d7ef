//! The library's layering: each module of `src/` uses (through `crate::…` paths) only the
//! modules ARCHITECTURE.md places below it. Doc comments and unit-test modules are not
//! counted: a doc may link anywhere, and a unit test may build a scenario.

use std::collections::BTreeSet;
use std::path::Path;

/// Every module with the modules it may use; `error`, `cancel` and `scalar` are open to all.
const LAYERS: &[(&str, &[&str])] = &[
    ("spatial", &[]),
    ("model", &["spatial"]),
    ("dynamics", &["model", "spatial"]),
    ("vehicle", &["model", "spatial"]),
    ("environment", &["spatial"]),
    ("control", &["dynamics", "model", "spatial", "vehicle"]),
    (
        "plant",
        &["dynamics", "environment", "model", "spatial", "vehicle"],
    ),
    (
        "closed_loop",
        &[
            "control",
            "dynamics",
            "environment",
            "model",
            "optimal_control",
            "plant",
            "spatial",
            "vehicle",
        ],
    ),
    (
        "optimal_control",
        &[
            "dynamics",
            "environment",
            "model",
            "plant",
            "spatial",
            "vehicle",
        ],
    ),
    ("ode", &[]),
    ("lyapunov", &["ode"]),
    ("output", &[]),
    (
        "scenario",
        &[
            "closed_loop",
            "control",
            "dynamics",
            "environment",
            "model",
            "ode",
            "optimal_control",
            "output",
            "plant",
            "spatial",
            "vehicle",
        ],
    ),
    (
        "task",
        &[
            "closed_loop",
            "control",
            "dynamics",
            "environment",
            "model",
            "ode",
            "output",
            "plant",
            "scenario",
            "spatial",
            "vehicle",
        ],
    ),
    (
        "analysis",
        &[
            "closed_loop",
            "control",
            "dynamics",
            "environment",
            "lyapunov",
            "model",
            "ode",
            "output",
            "plant",
            "scenario",
            "spatial",
            "vehicle",
        ],
    ),
];

/// The `crate::MODULE` names used by the code (not the docs, not the unit tests) of `text`.
fn used_modules(text: &str) -> BTreeSet<String> {
    let mut used = BTreeSet::new();
    let mut lines = text.lines().peekable();
    while let Some(line) = lines.next() {
        let l = line.trim_start();
        if l.starts_with("#[cfg(test)]")
            && lines
                .peek()
                .is_some_and(|n| n.trim_start().starts_with("mod tests"))
        {
            break;
        }
        if l.starts_with("//") {
            continue;
        }
        for (i, _) in l.match_indices("crate::") {
            let name: String = l[i + 7..]
                .chars()
                .take_while(|c| c.is_ascii_lowercase() || *c == '_')
                .collect();
            used.insert(name);
        }
    }
    used
}

fn rust_files(dir: &Path, out: &mut Vec<std::path::PathBuf>) {
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            rust_files(&p, out);
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
}

#[test]
fn no_module_uses_a_layer_above_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let open = ["error", "cancel", "scalar"];
    let mut wrong = Vec::new();
    for (module, allowed) in LAYERS {
        let mut files = Vec::new();
        let dir = src.join(module);
        if dir.is_dir() {
            rust_files(&dir, &mut files);
        }
        let single = src.join(format!("{module}.rs"));
        if single.is_file() {
            files.push(single);
        }
        assert!(!files.is_empty(), "{module}: no source");
        for f in files {
            let text = std::fs::read_to_string(&f).unwrap();
            for used in used_modules(&text) {
                let fine = used == *module
                    || open.contains(&used.as_str())
                    || allowed.contains(&used.as_str());
                if !fine {
                    wrong.push(format!("{} uses crate::{used}", f.display()));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// The check sees through neither docs nor unit tests, and does see code.
#[test]
fn the_layer_check_reads_code_only() {
    let text = "//! see [`crate::analysis`]\nuse crate::model::Model;\n\
                /// [`crate::scenario`]\nfn f() {}\n#[cfg(test)]\nmod tests {\n    use crate::scenario::builtin;\n}\n";
    let used: Vec<String> = used_modules(text).into_iter().collect();
    assert_eq!(used, ["model"]);
}
