//! The documentation holds: every repository path `README.md` and `docs/` name exists, every
//! `docs/theory/<page>.md` (and equation) the code cites resolves, nothing cites the design
//! notes or issue numbers a reader cannot open, and the error table of
//! `docs/integration/errors.md` is what `vbm::ErrorKind::ALL` says (regenerate it with
//! `VBM_BLESS=1 cargo test --release --test docs`).

use std::path::{Path, PathBuf};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

fn files(dir: &Path, extensions: &[&str], out: &mut Vec<PathBuf>) {
    let Ok(entries) = std::fs::read_dir(dir) else {
        return;
    };
    for entry in entries {
        let path = entry.unwrap().path();
        let name = path.file_name().unwrap().to_string_lossy().to_string();
        if path.is_dir() {
            if !["target", "corpus", ".git", "node_modules"].contains(&name.as_str()) {
                files(&path, extensions, out);
            }
        } else if extensions.iter().any(|e| name.ends_with(e)) {
            out.push(path);
        }
    }
}

fn markdown_pages() -> Vec<PathBuf> {
    let mut pages = vec![root().join("README.md")];
    files(&root().join("docs"), &[".md"], &mut pages);
    pages
}

/// The first-level entries a repository path can start with.
const TOP: &[&str] = &[
    "src/",
    "case/",
    "cli/",
    "python/",
    "include/",
    "examples/",
    "tests/",
    "docs/",
    "airfoils/",
    "benches/",
    "packaging/",
    "fuzz/",
    ".ci/",
];

/// A backticked token or link target that names a repository path, cleaned of a trailing
/// `:line`, punctuation or anchor; `None` for anything else (a placeholder like `<rotor>`,
/// a command line, a URL).
fn repository_path(token: &str) -> Option<String> {
    let token = token.trim();
    if token.contains(' ')
        || token.contains('<')
        || token.contains('*')
        || token.contains("NAME")
        || token.contains('…')
        || token.contains("://")
    {
        return None;
    }
    let token = token.split('#').next()?;
    let token = token.split(':').next()?;
    let token = token.trim_end_matches(['.', ',', ';', ')']);
    let top_file = [
        "README.md",
        "CHANGELOG.md",
        "Cargo.toml",
        "build.rs",
        "cbindgen.toml",
    ];
    (TOP.iter().any(|t| token.starts_with(t)) || top_file.contains(&token))
        .then(|| token.to_string())
}

#[test]
fn every_path_the_readme_and_the_docs_name_exists() {
    let mut missing = Vec::new();
    for page in markdown_pages() {
        let text = std::fs::read_to_string(&page).unwrap();
        let page_dir = page.parent().unwrap();
        let shown = page.strip_prefix(root()).unwrap().display().to_string();
        // Backticked paths, from the repository root.
        for (k, token) in text.split('`').enumerate() {
            if k % 2 == 1 {
                if let Some(path) = repository_path(token) {
                    if !root().join(&path).exists() {
                        missing.push(format!("{shown}: `{path}`"));
                    }
                }
            }
        }
        // Markdown links, relative to the page.
        for part in text.split("](").skip(1) {
            let target = part.split(')').next().unwrap_or("");
            if target.starts_with("http") || target.starts_with('#') {
                continue;
            }
            let file = target.split('#').next().unwrap_or("");
            if !file.is_empty() && !page_dir.join(file).exists() {
                missing.push(format!("{shown}: link ({target})"));
            }
        }
    }
    assert!(
        missing.is_empty(),
        "paths that do not exist:\n{}",
        missing.join("\n")
    );
}

/// The equation numbers of a theory page: `(n)` at the end of a line in a code block.
fn equations(page: &str) -> Vec<u32> {
    page.lines()
        .filter_map(|l| {
            let l = l.trim_end();
            let open = l.rfind('(')?;
            l.ends_with(')')
                .then(|| l[open + 1..l.len() - 1].parse().ok())
                .flatten()
        })
        .collect()
}

/// The equation numbers a citation's text after the page names: `eq. 4`, `eqs. 1–9`,
/// `eqs. 2–3`, `eqs. 7–8` (a range gives its ends).
fn cited_equations(after: &str) -> Vec<u32> {
    let after = after.trim_start_matches(['`', ')', ' ']);
    let rest = if let Some(r) = after.strip_prefix("eqs. ") {
        r
    } else if let Some(r) = after.strip_prefix("eq. ") {
        r
    } else {
        return Vec::new();
    };
    let spec: String = rest
        .chars()
        .take_while(|c| c.is_ascii_digit() || *c == '–' || *c == '-')
        .collect();
    spec.split(['–', '-'])
        .filter_map(|n| n.parse().ok())
        .collect()
}

#[test]
fn every_theory_page_and_equation_the_code_cites_exists() {
    let mut sources = Vec::new();
    for dir in [
        "src",
        "case/src",
        "cli/src",
        "python/src",
        "python/vbm",
        "include",
        "examples",
    ] {
        files(
            &root().join(dir),
            &[".rs", ".py", ".h", ".f90", ".c", ".cpp"],
            &mut sources,
        );
    }
    let mut problems = Vec::new();
    let mut cited = 0;
    for file in sources {
        let text = std::fs::read_to_string(&file).unwrap();
        for (at, _) in text.match_indices("docs/theory/") {
            let rest = &text[at..];
            let end = rest.find(".md").map(|e| e + 3);
            let Some(end) = end else { continue };
            let page = &rest[..end];
            cited += 1;
            let shown = file.strip_prefix(root()).unwrap().display().to_string();
            let Ok(body) = std::fs::read_to_string(root().join(page)) else {
                problems.push(format!("{shown}: {page} does not exist"));
                continue;
            };
            let numbers = equations(&body);
            for n in cited_equations(&rest[end..]) {
                if !numbers.contains(&n) {
                    problems.push(format!("{shown}: {page} has no equation ({n})"));
                }
            }
        }
    }
    assert!(cited > 20, "only {cited} citations found");
    assert!(problems.is_empty(), "{}", problems.join("\n"));
}

#[test]
fn nothing_cites_the_design_notes_or_issue_numbers() {
    let mut texts = Vec::new();
    for dir in [
        "src",
        "case",
        "cli/src",
        "cli/tests",
        "python",
        "include",
        "examples",
        "docs",
    ] {
        files(
            &root().join(dir),
            &[
                ".rs", ".py", ".h", ".f90", ".c", ".cpp", ".md", ".json", ".sh", ".toml",
            ],
            &mut texts,
        );
    }
    texts.push(root().join("README.md"));
    let mut found = Vec::new();
    for file in texts {
        let text = std::fs::read_to_string(&file).unwrap_or_default();
        for (n, line) in text.lines().enumerate() {
            let words: Vec<&str> = line
                .split(|c: char| !c.is_alphanumeric())
                .filter(|w| !w.is_empty())
                .collect();
            let spec = words.contains(&"SPEC");
            let seed = words
                .windows(2)
                .any(|w| w[0] == "seed" && w[1].starts_with("00"));
            let issue = words
                .windows(2)
                .any(|w| w[0].eq_ignore_ascii_case("issue") && w[1].parse::<u32>().is_ok());
            if spec || seed || issue || line.contains("reference/00") {
                let shown = file.strip_prefix(root()).unwrap().display();
                found.push(format!("{shown}:{}: {}", n + 1, line.trim()));
            }
        }
    }
    assert!(
        found.is_empty(),
        "cite docs/theory or the literature instead:\n{}",
        found.join("\n")
    );
}

/// The Markdown table of every error kind, from the library's one list.
fn kinds_table() -> String {
    let mut table = String::from(
        "| kind | C status | Python exception (`vbm.errors`) | `vbm` exit code |\n| --- | --- | --- | --- |\n",
    );
    for k in vbm::ErrorKind::ALL {
        table.push_str(&format!(
            "| {:?} | `{}` = {} | `{}` | {} |\n",
            k.kind, k.status_name, k.status, k.exception, k.exit_code
        ));
    }
    table
}

#[test]
fn the_error_table_is_the_libraries_list_of_kinds() {
    let path = root().join("docs/integration/errors.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let (start, end) = ("<!-- kinds: generated -->\n", "<!-- /kinds -->");
    let a = text.find(start).expect("the start marker") + start.len();
    let b = text.find(end).expect("the end marker");
    let generated = kinds_table();
    if std::env::var_os("VBM_BLESS").is_some() {
        let updated = format!("{}{generated}{}", &text[..a], &text[b..]);
        std::fs::write(&path, updated).unwrap();
        return;
    }
    assert!(
        text[a..b] == generated,
        "docs/integration/errors.md's error table is out of date: run `VBM_BLESS=1 cargo test --release --test docs`"
    );
}
