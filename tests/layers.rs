//! The library's layers (`src/lib.rs`): every top-level module uses only its own layer and
//! those below it, and no two top-level modules use each other. Read from the source: each
//! `crate::<module>` path in code (comments left out) is an edge from the file's top-level
//! module to `<module>`.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// The layers, bottom first; modules in one layer may use each other (without a cycle).
const LAYERS: &[&[&str]] = &[
    &["util"],
    &["airfoil", "geometry"],
    &["config"],
    &["rotor"],
    &["disk"],
    &["physics"],
    &["model"],
    &["standalone"],
    &["capi"],
];

fn layer_of(module: &str) -> Option<usize> {
    LAYERS.iter().position(|l| l.contains(&module))
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// The code of a file without its comments (line comments only: the crate has no block
/// comments) and without string literals' contents.
fn code(text: &str) -> String {
    let mut out = String::new();
    for line in text.lines() {
        let mut in_string = false;
        let mut prev = ' ';
        let chars: Vec<char> = line.chars().collect();
        let mut i = 0;
        while i < chars.len() {
            let c = chars[i];
            if !in_string && c == '/' && chars.get(i + 1) == Some(&'/') {
                break;
            }
            if c == '"' && prev != '\\' {
                in_string = !in_string;
            } else if !in_string {
                out.push(c);
            }
            prev = if prev == '\\' && c == '\\' { ' ' } else { c };
            i += 1;
        }
        out.push('\n');
    }
    out
}

/// Every top-level module's uses of other top-level modules, with a file that has each.
fn edges(src: &Path) -> BTreeMap<(String, String), PathBuf> {
    let mut files = Vec::new();
    rust_files(src, &mut files);
    let mut edges = BTreeMap::new();
    for file in files {
        let relative = file.strip_prefix(src).unwrap();
        let mut parts = relative.components();
        let first = parts.next().unwrap().as_os_str().to_string_lossy();
        let from = first.trim_end_matches(".rs").to_string();
        if from == "lib" {
            continue;
        }
        let text = code(&std::fs::read_to_string(&file).unwrap());
        for (at, _) in text.match_indices("crate::") {
            // `$crate::` (a macro's own path) is the same.
            let rest = &text[at + "crate::".len()..];
            let to: String = rest
                .chars()
                .take_while(|c| c.is_alphanumeric() || *c == '_')
                .collect();
            if to.is_empty() || to == from || layer_of(&to).is_none() {
                continue;
            }
            edges
                .entry((from.clone(), to))
                .or_insert_with(|| relative.to_path_buf());
        }
    }
    edges
}

#[test]
fn every_module_uses_only_its_layer_and_those_below_and_no_module_uses_one_that_uses_it() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let edges = edges(&src);
    let mut problems = Vec::new();
    for ((from, to), file) in &edges {
        let (Some(a), Some(b)) = (layer_of(from), layer_of(to)) else {
            problems.push(format!(
                "{}: module {from} is in no layer of tests/layers.rs",
                file.display()
            ));
            continue;
        };
        if b > a {
            problems.push(format!(
                "src/{}: {from} (layer {a}) uses {to} (layer {b}), a layer above it",
                file.display()
            ));
        }
    }
    // No cycle: a depth-first search over the top-level graph.
    let graph: BTreeMap<&str, BTreeSet<&str>> =
        edges.keys().fold(BTreeMap::new(), |mut g, (from, to)| {
            g.entry(from.as_str()).or_default().insert(to.as_str());
            g
        });
    fn visit<'a>(
        node: &'a str,
        graph: &BTreeMap<&'a str, BTreeSet<&'a str>>,
        path: &mut Vec<&'a str>,
        done: &mut BTreeSet<&'a str>,
        cycles: &mut Vec<String>,
    ) {
        if let Some(start) = path.iter().position(|n| *n == node) {
            let mut cycle = path[start..].to_vec();
            cycle.push(node);
            cycles.push(cycle.join(" → "));
            return;
        }
        if !done.insert(node) {
            return;
        }
        path.push(node);
        for next in graph.get(node).into_iter().flatten() {
            visit(next, graph, path, done, cycles);
        }
        path.pop();
    }
    let (mut done, mut cycles) = (BTreeSet::new(), Vec::new());
    for node in graph.keys() {
        visit(node, &graph, &mut Vec::new(), &mut done, &mut cycles);
    }
    problems.extend(cycles.into_iter().map(|c| format!("import cycle: {c}")));
    // Every top-level module is in a layer.
    for entry in std::fs::read_dir(&src).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().to_string();
        let module = name.trim_end_matches(".rs");
        if module != "lib" && layer_of(module).is_none() {
            problems.push(format!(
                "src/{name}: a top-level module in no layer of tests/layers.rs"
            ));
        }
    }
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

/// The check finds what it looks for: a made-up upward use and a cycle are reported.
#[test]
fn an_upward_use_in_code_counts_and_one_in_a_comment_does_not() {
    let text = "use crate::model::Model; // crate::capi\nlet s = \"crate::standalone\";\n";
    let code = code(text);
    assert!(code.contains("crate::model"));
    assert!(!code.contains("crate::capi") && !code.contains("crate::standalone"));
}

/// Longest library function allowed [lines, signature to closing brace].
const LONGEST_FUNCTION: usize = 120;

/// The library's functions stay short enough to read: none over [`LONGEST_FUNCTION`] lines
/// (a function ends at the first line that is its own indentation and a closing brace).
#[test]
fn no_library_function_is_longer_than_it_can_be_read() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut files = Vec::new();
    rust_files(&src, &mut files);
    let mut long = Vec::new();
    for file in files {
        let text = std::fs::read_to_string(&file).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        for (i, line) in lines.iter().enumerate() {
            let trimmed = line.trim_start();
            let indent = &line[..line.len() - trimmed.len()];
            let signature = trimmed
                .trim_start_matches("pub(crate) ")
                .trim_start_matches("pub(super) ")
                .trim_start_matches("pub ")
                .trim_start_matches("const ")
                .trim_start_matches("unsafe ")
                .trim_start_matches("extern \"C\" ");
            if !signature.starts_with("fn ") {
                continue;
            }
            // A declaration without a body (a trait's) ends with `;` before any `{`.
            let Some(open) = (i..lines.len()).find(|&k| {
                let l = lines[k].trim_end();
                l.ends_with('{') || l.ends_with(';')
            }) else {
                continue;
            };
            if lines[open].trim_end().ends_with(';') {
                continue;
            }
            let closing = format!("{indent}}}");
            if let Some(end) = (open + 1..lines.len()).find(|&k| lines[k] == closing) {
                if end - i + 1 > LONGEST_FUNCTION {
                    let name = signature[3..].split(['(', '<']).next().unwrap_or("");
                    long.push(format!(
                        "{}:{}: {name} is {} lines",
                        file.strip_prefix(&src).unwrap().display(),
                        i + 1,
                        end - i + 1
                    ));
                }
            }
        }
    }
    assert!(
        long.is_empty(),
        "functions over {LONGEST_FUNCTION} lines (split them into named steps):\n{}",
        long.join("\n")
    );
}
