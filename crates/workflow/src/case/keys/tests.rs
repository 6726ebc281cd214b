//! The key table against the schema and the README, so that neither can drift from it:
//! every key the parser takes is declared once and every declared key is taken; every
//! default the table gives is the one a parsed case gets; every unit is named in its row; and
//! the README's key table is the table's [`markdown`], byte for byte. Numbers compare exactly:
//! the schema's default is parsed from the same text the table shows.

use super::*;
use serde_json::Value;
use std::collections::BTreeSet;

/// A coupled case that gives only what has no default; `[flow]` and `[sleep]` are present, so
/// that their keys take their defaults.
const MINIMAL: &str = "[[classes]]\nname = \"a\"\ndiameter = 5e-3\ncount = 10\n[flow]\n[sleep]\n";

/// [`MINIMAL`] with the sections and keys it leaves out: every key of the schema present.
const FULL: &str = "[[classes]]\nname = \"a\"\ndiameter = 5e-3\ncount = 10\n[flow]\n[sleep]\n\
                    [shaking]\namplitude = 1.0\nperiod = 1.0\ndepth = 0.01\n[grains]\nreference_diameter = 5e-3\n";

/// The README, from the repository's root.
const README: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../README.md");

/// A case as the parser reads `text` (its defaults, not checked), as JSON: an absent option
/// is a null. `[numerics]` and `[engine]` are put back where the serializer leaves them out
/// at their defaults.
fn schema(text: &str) -> Value {
    let case: Case = toml::from_str(text).unwrap();
    let mut value = serde_json::to_value(&case).unwrap();
    value["numerics"] = serde_json::to_value(&case.numerics).unwrap();
    value["engine"] = serde_json::to_value(&case.engine).unwrap();
    value
}

/// The value of the key named `name` in `schema`; `classes[]` reads the first class.
fn value_of<'a>(schema: &'a Value, name: &str) -> Option<&'a Value> {
    name.split('.')
        .try_fold(schema, |v, part| match part.strip_suffix("[]") {
            Some(array) => v.get(array)?.get(0),
            None => v.get(part),
        })
}

/// The dotted names of the leaves under `value`.
fn leaves(value: &Value, prefix: &str, names: &mut BTreeSet<String>) {
    match value {
        Value::Object(fields) => {
            for (field, v) in fields {
                leaves(v, &format!("{prefix}{field}."), names);
            }
        }
        Value::Array(items) if items.first().is_some_and(Value::is_object) => {
            leaves(&items[0], &format!("{}[].", prefix.trim_end_matches('.')), names);
        }
        _ => {
            names.insert(prefix.trim_end_matches('.').to_string());
        }
    }
}

/// The block of README.md's lines from the key table's header to its last row, as byte
/// offsets.
fn table_in(readme: &str) -> std::ops::Range<usize> {
    let start = readme
        .find("| key | default | meaning |\n")
        .expect("README.md has no key table");
    let mut end = start;
    for line in readme[start..].split_inclusive('\n') {
        if !line.starts_with("| ") {
            break;
        }
        end += line.len();
    }
    start..end
}

#[test]
fn the_readme_key_table_is_the_generated_one() {
    let readme = std::fs::read_to_string(README).unwrap();
    let block = table_in(&readme);
    let generated = markdown();
    if std::env::var_os("SHEETFLOW_WRITE_README").is_some_and(|v| v == "1") {
        let mut written = readme.clone();
        written.replace_range(block, &generated);
        std::fs::write(README, written).unwrap();
        return;
    }
    let shown = &readme[block];
    let differ = shown
        .lines()
        .zip(generated.lines())
        .position(|(a, b)| a != b)
        .map_or_else(
            || {
                format!(
                    "the README has {} lines, the table {}",
                    shown.lines().count(),
                    generated.lines().count()
                )
            },
            |at| format!("line {} of the table differs", at + 1),
        );
    assert!(
        shown == generated,
        "README.md's key table is not case/keys.rs's ({differ}); regenerate it with \
         SHEETFLOW_WRITE_README=1 cargo test -p sheetflow --lib the_readme_key_table_is_the_generated_one"
    );
}

/// The keys the parser takes are the fields the schema serializes (a case serialized to JSON
/// parses again, so the names are the parser's), and the table declares each once.
#[test]
fn every_key_the_parser_takes_is_declared_once_and_every_declared_key_is_taken() {
    let full = schema(FULL);
    serde_json::from_value::<Case>(full.clone()).expect("the serialized names are the parser's");
    let mut taken = BTreeSet::new();
    leaves(&full, "", &mut taken);
    let mut declared = BTreeSet::new();
    for key in keys() {
        assert!(declared.insert(key.name.to_string()), "{} is declared twice", key.name);
    }
    let undeclared: Vec<_> = taken.difference(&declared).collect();
    let untaken: Vec<_> = declared.difference(&taken).collect();
    assert!(
        undeclared.is_empty() && untaken.is_empty(),
        "taken by the parser but not in case/keys.rs: {undeclared:?}; in case/keys.rs but not taken: {untaken:?}"
    );
}

/// Whether a default the parser gives is `default`'s. Computed defaults are not compared; a
/// key without a default is absent, or (a class's name, diameter, count) refused when left out.
fn agrees(name: &str, default: KeyDefault, parsed: Option<&Value>) -> bool {
    let absent = parsed.is_none_or(Value::is_null);
    match default {
        Number(_) => parsed.and_then(Value::as_f64) == Some(number(name)),
        Choice(text) => parsed.and_then(Value::as_str) == Some(text),
        Flag(on) => parsed.and_then(Value::as_bool) == Some(on),
        Computed(_) => true,
        Unset => absent,
        Required if absent => true,
        Required => {
            let field = name.rsplit('.').next().unwrap();
            let without: String = MINIMAL
                .lines()
                .filter(|l| !l.starts_with(&format!("{field} = ")))
                .map(|l| format!("{l}\n"))
                .collect();
            toml::from_str::<Case>(&without).is_err()
        }
    }
}

#[test]
fn every_default_in_the_table_is_the_one_a_parsed_case_gets() {
    let minimal = schema(MINIMAL);
    let drift: Vec<String> = keys()
        .filter(|k| !agrees(k.name, k.default, value_of(&minimal, k.name)))
        .map(|k| {
            format!(
                "{}: the table gives {:?}, a parsed case {:?}",
                k.name,
                k.default,
                value_of(&minimal, k.name)
            )
        })
        .collect();
    assert!(drift.is_empty(), "{}", drift.join("\n"));
}

/// Units the README may spell out in words.
const SPELT: &[(&str, &str)] = &[("s", "seconds"), ("°", "degrees")];

/// Whether `unit` stands in `text` as a whole symbol (not the "m" of "m/s" or of "kg/m³").
fn names_unit(text: &str, unit: &str) -> bool {
    let joins = |c: char| c.is_alphanumeric() || "_/²³".contains(c);
    text.match_indices(unit).any(|(at, _)| {
        let before = text[..at].chars().next_back();
        let after = text[at + unit.len()..].chars().next();
        !before.is_some_and(joins) && !after.is_some_and(joins)
    })
}

#[test]
fn every_unit_is_named_in_its_row_or_its_range() {
    let mut unnamed = Vec::new();
    for row in ROWS {
        for key in row.keys.iter().filter(|k| !k.unit.is_empty()) {
            let word = SPELT
                .iter()
                .find(|(symbol, _)| *symbol == key.unit)
                .map(|(_, word)| *word);
            let texts = [row.sentence, &row.default_cell(), key.range.map_or("", |r| r.meaning)];
            let named = texts
                .iter()
                .any(|t| names_unit(t, key.unit) || word.is_some_and(|w| t.contains(w)));
            if !named {
                unnamed.push(format!("{} ({})", key.name, key.unit));
            }
        }
    }
    assert!(unnamed.is_empty(), "units no text of their row names: {unnamed:?}");
}

/// A row with a label names each of its keys there.
#[test]
fn a_rows_label_names_each_of_its_keys() {
    for row in ROWS.iter().filter(|r| r.label.is_some()) {
        let label = row.key_cell();
        for key in row.keys {
            let field = key.name.rsplit('.').next().unwrap();
            assert!(label.contains(field), "{label} does not name {}", key.name);
        }
    }
}
