//! User-defined equation files: the Lorenz file reproduces the built-in system, and bad
//! files give one error with line and column.

use muav::lyapunov::*;

const LORENZ_FILE: &str = include_str!("../../examples/equations/lorenz.ode");

#[test]
fn lorenz_file_reproduces_the_built_in_system() {
    let eqs = EquationSystem::from_file("examples/equations/lorenz.ode").unwrap();
    assert_eq!(eqs, EquationSystem::parse(LORENZ_FILE).unwrap());
    assert_eq!(eqs.state_names(), ["x", "y", "z"]);
    assert_eq!(eqs.parameter_names(), ["sigma", "rho", "beta"]);
    assert_eq!(eqs.parameter("beta"), Some(8.0 / 3.0));
    let lorenz = Lorenz::default();
    assert_eq!(eqs.initial_state(), lorenz.initial_state());

    // Same right-hand side and Jacobian at a few points, bit for bit.
    let mut file_sys = AdSystem::new(eqs.clone());
    let mut built_in = AdSystem::new(lorenz);
    for x in [[1.0, 2.0, 3.0], [-7.5, 0.25, 30.0], [1e-3, -12.0, 5.5]] {
        let (mut f1, mut f2) = ([0.0; 3], [0.0; 3]);
        let (mut j1, mut j2) = ([0.0; 9], [0.0; 9]);
        file_sys
            .rhs_and_jacobian(0.0, &x, &mut f1, &mut j1)
            .unwrap();
        built_in
            .rhs_and_jacobian(0.0, &x, &mut f2, &mut j2)
            .unwrap();
        assert_eq!(f1, f2);
        assert_eq!(j1, j2);
    }

    // Same spectrum for the same settings: the arithmetic is identical (products with a
    // parameter are evaluated as `expression * value`, like the built-in code), so the
    // runs agree exactly, not just to 1e-10.
    let o = LyapunovOptions {
        t_end: 60.0,
        transient: 10.0,
        ..LyapunovOptions::default()
    };
    let a = lyapunov_spectrum(&mut file_sys, &eqs.initial_state(), &o).unwrap();
    let b = lyapunov_spectrum(&mut built_in, &lorenz.initial_state(), &o).unwrap();
    assert_eq!(a.exponents, b.exponents);
    assert_eq!(a.history, b.history);
}

#[test]
fn changing_a_parameter_changes_the_system() {
    let mut eqs = EquationSystem::parse(LORENZ_FILE).unwrap();
    eqs.set_parameter("rho", 10.0).unwrap();
    let mut dx = [0.0; 3];
    eqs.eval(0.0, &[1.0, 0.0, 0.0], &mut dx, &mut ()).unwrap();
    assert_eq!(dx, [-10.0, 10.0, 0.0]);
}

/// The error for `text`, as (line, column, message).
fn error_of(text: &str) -> (usize, usize, String) {
    match EquationSystem::parse(text) {
        Ok(_) => panic!("accepted a bad file:\n{text}"),
        Err(e) => (e.line, e.column, e.message),
    }
}

fn file(equations: &str) -> String {
    format!("[parameters]\na = 2\n[variables]\nx = 1\ny = 0\n[equations]\n{equations}")
}

#[test]
fn bad_files_name_line_and_column() {
    // (file, line, column, words the message must contain)
    let cases: Vec<(String, usize, usize, &str)> = vec![
        (file("x' = y\ny' = a*q\n"), 8, 8, "unknown identifier 'q'"),
        (file("x' = y\ny' = a*(x + 1\n"), 8, 14, "missing ')'"),
        (
            file("x' = y\ny' = a * * x\n"),
            8,
            10,
            "expected an expression",
        ),
        (
            file("x' = y\ny' = foo(x)\n"),
            8,
            6,
            "unknown function 'foo'",
        ),
        (
            file("x' = y\ny' = sin(x, y)\n"),
            8,
            6,
            "takes 1 argument, 2 given",
        ),
        (
            file("x' = y\ny' = sin()\n"),
            8,
            6,
            "takes 1 argument, 0 given",
        ),
        (file("x' = y\ny' = sin\n"), 8, 6, "is a function"),
        (file("x' = y\n"), 5, 1, "variable 'y' has no equation"),
        (
            file("x' = y\nx' = 1\ny' = 0\n"),
            8,
            1,
            "duplicate equation for 'x'",
        ),
        (
            file("x' = y\ny' = x\nz' = 1\n"),
            9,
            1,
            "not a declared variable",
        ),
        (file("x' = y\ny' = x)\n"), 8, 7, "unmatched ')'"),
        (file("x' = y\ny' = x y\n"), 8, 8, "missing operator"),
        (file("x' = y\ny' = 2x\n"), 8, 7, "write '*'"),
        (
            file("x' = y\ny' = x $ 2\n"),
            8,
            8,
            "unexpected character '$'",
        ),
        (file("x' = y\ny =  x\n"), 8, 3, "apostrophe"),
        (file("x' = y\ny' =\n"), 8, 5, "expected an expression"),
        (file("x' = y\ny' = x^\n"), 8, 8, "expected an expression"),
        (
            "[parameters]\na = 1\na = 2\n[variables]\nx = 0\n[equations]\nx' = a\n".into(),
            3,
            1,
            "duplicate name 'a' (first defined on line 2)",
        ),
        (
            "[parameters]\nx = 1\n[variables]\nx = 0\n[equations]\nx' = 1\n".into(),
            4,
            1,
            "duplicate name 'x'",
        ),
        (
            "[variables]\nx = 0\n[parameters]\nk = x\n[equations]\nx' = 1\n".into(),
            4,
            5,
            "'x' is not a constant",
        ),
        (
            "[parameters]\nk = r\nr = 1\n[variables]\nx = 0\n[equations]\nx' = 1\n".into(),
            2,
            5,
            "defined before they are used",
        ),
        ("[variables]\nsin = 1\n".into(), 2, 1, "reserved"),
        ("[variables]\nt = 1\n".into(), 2, 1, "reserved"),
        ("x = 1\n".into(), 1, 1, "section header"),
        ("[vars]\n".into(), 1, 2, "unknown section [vars]"),
        (
            "[parameters]\n# none\n".into(),
            2,
            1,
            "no variables declared",
        ),
        (
            "[variables]\nx = 1/0\n[equations]\nx' = 1\n".into(),
            2,
            5,
            "not finite",
        ),
        ("[variables]\nx = 1e999\n".into(), 2, 5, "out of range"),
        ("[variables]\nx 1\n".into(), 2, 3, "expected '='"),
    ];
    for (text, line, column, words) in cases {
        let (l, c, m) = error_of(&text);
        assert!(
            (l, c) == (line, column) && m.contains(words),
            "file:\n{text}\ngave {l}:{c}: {m}\nwanted {line}:{column}: …{words}…"
        );
    }
}

#[test]
fn deep_nesting_is_an_error_not_a_stack_overflow() {
    let deep = format!("{}x{}", "(".repeat(100_000), ")".repeat(100_000));
    let (l, _, m) = error_of(&file(&format!("x' = {deep}\ny' = 0\n")));
    assert_eq!(l, 7);
    assert!(m.contains("nested too deeply"), "{m}");
    let minus = format!("{}x", "-".repeat(100_000));
    let (_, _, m) = error_of(&file(&format!("x' = {minus}\ny' = 0\n")));
    assert!(m.contains("nested too deeply"), "{m}");
    // A long flat sum builds a deep tree too.
    let long = vec!["x"; 100_000].join(" + ");
    let (_, _, m) = error_of(&file(&format!("x' = {long}\ny' = 0\n")));
    assert!(m.contains("nested too deeply"), "{m}");
    // A moderately long one is fine.
    let ok = vec!["x"; 400].join(" + ");
    EquationSystem::parse(&file(&format!("x' = {ok}\ny' = 0\n"))).unwrap();
}

#[test]
fn file_errors_carry_the_path() {
    let dir = std::env::temp_dir().join(format!("muav_lyap_eq_{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("bad.ode");
    std::fs::write(&path, "[variables]\nx = 1\n[equations]\nx' = cos(x\n").unwrap();
    let e = EquationSystem::from_file(&path).unwrap_err();
    let text = e.to_string();
    assert!(
        text.starts_with(&format!("{}:4:11: missing ')'", path.display())),
        "{text}"
    );
    assert!(matches!(e, muav::error::Error::Input { .. }));
    let missing = EquationSystem::from_file(dir.join("none.ode")).unwrap_err();
    assert!(matches!(missing, muav::error::Error::Io { .. }));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn comments_blank_lines_and_any_equation_order() {
    let text = "\n# a comment\n[variables]   # trailing comment\nx = 1\ny = 2\n\n[equations]\ny' = -x   # oscillator\nx' = y\n";
    let eqs = EquationSystem::parse(text).unwrap();
    let mut dx = [0.0; 2];
    eqs.eval(0.0, &[1.0, 2.0], &mut dx, &mut ()).unwrap();
    assert_eq!(dx, [2.0, -1.0]);
}
