//! The configuration reference, generated from the schema's own types.
//!
//! Each configuration struct is declared inside [`documented!`](crate::documented), which keeps
//! the struct as written and records beside it a [`Table`]: the struct's doc comment and, per
//! field, its Rust name, type and doc comment (which states units, ranges and defaults). The JSON
//! keys come from serde itself (the field list its derived `Deserialize` hands a deserializer,
//! after renames), so the reference cannot disagree with what the parser accepts.
//! `vbm config-reference` prints the Markdown; `docs/guide/config-reference.md` is a copy a test keeps
//! current.

use serde::de::{self, Deserialize, Deserializer, Visitor};

/// One field of a configuration struct.
#[derive(Clone, Copy, Debug)]
pub struct Field {
    /// The Rust field name.
    pub name: &'static str,
    /// The Rust type as written.
    pub ty: &'static str,
    /// The field's doc comment.
    pub doc: &'static str,
}

/// A configuration struct's entry in the reference.
#[derive(Clone, Copy, Debug)]
pub struct Table {
    /// The struct's name.
    pub name: &'static str,
    /// The struct's doc comment.
    pub doc: &'static str,
    /// The fields in declaration order.
    pub fields: &'static [Field],
    /// The JSON keys in declaration order, as serde reads them.
    pub keys: fn() -> &'static [&'static str],
}

/// A configuration struct with its reference table.
pub trait Documented {
    /// The struct's table.
    const TABLE: Table;
}

/// Declares a configuration struct and its [`Documented`] table; the struct is emitted as
/// written. Every field needs a doc comment; the struct must derive `Deserialize`.
#[macro_export]
macro_rules! documented {
    (
        $(#[$($struct_attr:tt)*])*
        $vis:vis struct $name:ident {
            $( $(#[$($field_attr:tt)*])* $field_vis:vis $field:ident : $ty:ty ),* $(,)?
        }
    ) => {
        $(#[$($struct_attr)*])*
        $vis struct $name {
            $( $(#[$($field_attr)*])* $field_vis $field: $ty ),*
        }

        impl $crate::config::reference::Documented for $name {
            const TABLE: $crate::config::reference::Table = $crate::config::reference::Table {
                name: stringify!($name),
                doc: $crate::doc_text!($([$($struct_attr)*])*),
                fields: &[$($crate::config::reference::Field {
                    name: stringify!($field),
                    ty: stringify!($ty),
                    doc: $crate::doc_text!($([$($field_attr)*])*),
                }),*],
                keys: $crate::config::reference::serde_keys::<$name>,
            };
        }
    };
}

/// The doc-comment lines among a list of bracketed attributes, one line each.
#[doc(hidden)]
#[macro_export]
macro_rules! doc_text {
    () => { "" };
    ([doc = $line:literal] $($rest:tt)*) => { concat!($line, "\n", $crate::doc_text!($($rest)*)) };
    ([$($other:tt)*] $($rest:tt)*) => { $crate::doc_text!($($rest)*) };
}

/// The JSON keys serde's derived `Deserialize` of `T` reads, in declaration order.
pub fn serde_keys<'de, T: Deserialize<'de>>() -> &'static [&'static str] {
    let mut capture = KeyCapture(&[]);
    let _ = T::deserialize(&mut capture);
    capture.0
}

/// A deserializer that only records the field list a struct asks for.
struct KeyCapture(&'static [&'static str]);

impl<'de> Deserializer<'de> for &mut KeyCapture {
    type Error = de::value::Error;

    fn deserialize_any<V: Visitor<'de>>(self, _: V) -> Result<V::Value, Self::Error> {
        Err(de::Error::custom("not a struct"))
    }

    fn deserialize_struct<V: Visitor<'de>>(
        self,
        _name: &'static str,
        fields: &'static [&'static str],
        _visitor: V,
    ) -> Result<V::Value, Self::Error> {
        self.0 = fields;
        Err(de::Error::custom("keys captured"))
    }

    serde::forward_to_deserialize_any! {
        bool i8 i16 i32 i64 i128 u8 u16 u32 u64 u128 f32 f64 char str string bytes byte_buf
        option unit unit_struct newtype_struct seq tuple tuple_struct map enum identifier
        ignored_any
    }
}

/// The reference as Markdown: a title, a note, then one section per table.
pub fn markdown(title: &str, note: &str, tables: &[Table]) -> String {
    let mut out = format!("# {title}\n\n{note}\n");
    for table in tables {
        out.push_str(&format!(
            "\n## {}\n\n{}\n\n| key | type | meaning |\n| --- | --- | --- |\n",
            table.name,
            one_line(table.doc)
        ));
        for (key, field) in (table.keys)().iter().zip(table.fields) {
            out.push_str(&format!(
                "| `{key}` | `{}` | {} |\n",
                field.ty.replace('|', "\\|"),
                one_line(field.doc).replace('|', "\\|")
            ));
        }
    }
    out
}

/// Doc-comment lines joined into one line; units written `\[m]` (so that rustdoc does not
/// take them for links) lose the backslash.
fn one_line(doc: &str) -> String {
    doc.lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join(" ")
        .replace("\\[", "[")
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::schema;

    #[test]
    fn every_table_has_one_documented_key_per_field_as_serde_reads_them() {
        for table in schema::TABLES {
            let keys = (table.keys)();
            assert_eq!(keys.len(), table.fields.len(), "{}", table.name);
            assert!(!table.doc.trim().is_empty(), "{} has no doc", table.name);
            for field in table.fields {
                assert!(
                    !field.doc.trim().is_empty(),
                    "{}.{}",
                    table.name,
                    field.name
                );
            }
        }
    }

    #[test]
    fn the_keys_are_those_the_parser_lists_for_an_unknown_key() {
        // serde_json's own message for an unknown key lists what the parser accepts.
        let error = serde_json::from_str::<schema::StationConfig>(r#"{"nonsense": 1}"#)
            .unwrap_err()
            .to_string();
        let listed: String = serde_keys::<schema::StationConfig>()
            .iter()
            .map(|k| format!("`{k}`"))
            .collect::<Vec<_>>()
            .join(", ");
        assert!(error.contains(&listed), "{error} vs {listed}");
        assert_eq!(listed, "`r_over_R`, `chord`, `twist_deg`, `airfoil`");
    }

    #[test]
    fn a_rotor_row_carries_the_renamed_key_type_and_doc() {
        let text = markdown("t", "n", schema::TABLES);
        assert!(text.contains("## RotorConfig"));
        assert!(text.contains("| `tip_radius` | `f64` | Tip radius R [m] (> 0). Required. |"));
        assert!(
            text.contains("| `r_over_R` | `f64` |"),
            "serde renames are applied"
        );
    }
}
