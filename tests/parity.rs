//! The bindings as a checked mirror: `docs/integration/parity.md` has a row for every public
//! method of `vbm::Model`, and every C, Fortran and Python name it gives exists.

use std::collections::BTreeSet;
use std::path::Path;

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn read(path: &str) -> String {
    std::fs::read_to_string(root().join(path)).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// The public methods of `impl Model` blocks in the model's files.
fn model_methods() -> BTreeSet<String> {
    let mut methods = BTreeSet::new();
    for entry in std::fs::read_dir(root().join("src/model")).unwrap() {
        let text = std::fs::read_to_string(entry.unwrap().path()).unwrap();
        let mut in_model = false;
        for line in text.lines() {
            if line.starts_with("impl ") {
                in_model = line.starts_with("impl Model {");
            } else if line == "}" {
                in_model = false;
            }
            if let Some(rest) = line.strip_prefix("    pub fn ").filter(|_| in_model) {
                let name: String = rest
                    .chars()
                    .take_while(|c| c.is_alphanumeric() || *c == '_')
                    .collect();
                methods.insert(name);
            }
        }
    }
    methods
}

/// The table's rows: the backticked names of each cell.
fn rows() -> Vec<[Vec<String>; 4]> {
    let text = read("docs/integration/parity.md");
    let names = |cell: &str| -> Vec<String> {
        cell.split('`')
            .skip(1)
            .step_by(2)
            .map(|s| s.to_string())
            .collect()
    };
    text.lines()
        .filter(|l| l.starts_with("| `"))
        .map(|l| {
            let cells: Vec<&str> = l.split('|').map(str::trim).collect();
            // | rust | c | fortran | python | note |
            [
                names(cells[1]),
                names(cells[2]),
                names(cells[3]),
                names(cells[4]),
            ]
        })
        .collect()
}

#[test]
fn every_public_model_method_has_a_row_and_every_name_in_it_exists() {
    let methods = model_methods();
    assert!(methods.len() > 30, "found only {methods:?}");
    let rows = rows();
    let listed: BTreeSet<String> = rows.iter().map(|r| r[0][0].clone()).collect();
    let missing: Vec<&String> = methods.difference(&listed).collect();
    assert!(
        missing.is_empty(),
        "public Model methods without a row in docs/integration/parity.md: {missing:?}"
    );
    let stale: Vec<&String> = listed.difference(&methods).collect();
    assert!(
        stale.is_empty(),
        "rows for methods Model does not have: {stale:?}"
    );
    let header = read("include/vbm.h");
    let fortran = read("include/vbm.f90");
    let python = read("python/vbm/__init__.py");
    let mut problems = Vec::new();
    for [rust, c, f, py] in &rows {
        for name in c {
            if !header.contains(&format!(" {name}(")) {
                problems.push(format!("{}: C {name} is not in include/vbm.h", rust[0]));
            }
        }
        for name in f {
            if !fortran.contains(&format!("bind(c, name=\"{name}\")")) {
                problems.push(format!(
                    "{}: {name} is not bound in include/vbm.f90",
                    rust[0]
                ));
            }
        }
        for name in py {
            if !python.contains(&format!("def {name}(")) {
                problems.push(format!("{}: Python {name} is not in python/vbm", rust[0]));
            }
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}
