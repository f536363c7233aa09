//! The configuration reference in Markdown, generated from the configuration structs' own
//! source (`config.rs`): for every deserialised struct its doc comment, and per field the JSON
//! key (after serde renames), the Rust type and the field's doc comment (which states units,
//! ranges and defaults). `vbm config-reference` prints it; `docs/config-reference.md` is a
//! copy that a test keeps current.

/// The source the reference is generated from.
const SOURCE: &str = include_str!("config.rs");

/// The reference as Markdown.
pub fn markdown() -> String {
    let mut out = String::from(
        "# vbm configuration reference\n\nGenerated from `src/config.rs` by `vbm config-reference`; \
         do not edit. Keys are JSON object keys; unknown keys are errors.\n",
    );
    let lines: Vec<&str> = SOURCE.lines().collect();
    let mut doc: Vec<String> = Vec::new();
    let mut attributes: Vec<&str> = Vec::new();
    let mut i = 0;
    while i < lines.len() {
        let line = lines[i].trim();
        if let Some(text) = line.strip_prefix("///") {
            doc.push(text.trim().to_string());
        } else if line.starts_with("#[") {
            attributes.push(line);
        } else if let Some(rest) = line.strip_prefix("pub struct ") {
            let name = rest.split([' ', '{', '(']).next().unwrap_or_default();
            let deserialised = attributes.iter().any(|a| a.contains("Deserialize"));
            if deserialised && rest.trim_end().ends_with('{') {
                out.push_str(&format!("\n## {name}\n\n{}\n\n", doc.join(" ")));
                out.push_str("| key | type | meaning |\n| --- | --- | --- |\n");
                i = fields(&lines, i + 1, &mut out);
            }
            doc.clear();
            attributes.clear();
        } else {
            doc.clear();
            attributes.clear();
        }
        i += 1;
    }
    out
}

/// Writes the table rows of the struct body starting at line `start`; returns its last line.
fn fields(lines: &[&str], start: usize, out: &mut String) -> usize {
    let mut doc: Vec<String> = Vec::new();
    let mut rename: Option<String> = None;
    let mut i = start;
    while i < lines.len() {
        let line = lines[i].trim();
        if line == "}" {
            return i;
        }
        if let Some(text) = line.strip_prefix("///") {
            doc.push(text.trim().to_string());
        } else if line.starts_with("#[serde(") {
            if let Some(at) = line.find("rename = \"") {
                let name = &line[at + 10..];
                rename = name.split('"').next().map(str::to_string);
            }
        } else if let Some(rest) = line.strip_prefix("pub ") {
            if let Some((field, ty)) = rest.split_once(':') {
                let key = rename.take().unwrap_or_else(|| field.trim().to_string());
                let ty = ty.trim().trim_end_matches(',');
                out.push_str(&format!(
                    "| `{key}` | `{}` | {} |\n",
                    ty.replace('|', "\\|"),
                    doc.join(" ").replace('|', "\\|")
                ));
            }
            doc.clear();
        }
        i += 1;
    }
    i
}

#[cfg(test)]
mod tests {
    #[test]
    fn every_rotor_key_is_listed_with_its_doc() {
        let text = super::markdown();
        assert!(text.contains("## RotorConfig"));
        assert!(text.contains("| `tip_radius` | `f64` | Tip radius R [m] (> 0). Required. |"));
        assert!(text.contains("| `r_over_R` |"), "serde renames are applied");
        assert!(text.contains("## GridConfig"));
    }
}
