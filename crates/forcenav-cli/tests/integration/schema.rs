//! Issue 15 (scenario files): the scenario format has a reference. `forcenav schema` prints
//! the JSON Schema derived from the spec types and the markdown reference rendered from it;
//! the committed docs/scenario.schema.json and docs/scenario-format.md must be its output;
//! every key has a meaning and a visible default; `show` names the reference; and a missing
//! key inside `[[world.obstacles]]` names the element and its line.
use std::path::{Path, PathBuf};

use crate::common::{self, forcenav};
use serde_json::Value;

fn tmp(name: &str) -> PathBuf {
    common::tmp("schema", name)
}

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn stdout_of(args: &[&str]) -> String {
    let o = forcenav(args, &repo());
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    String::from_utf8(o.stdout).expect("utf-8")
}

fn schema() -> Value {
    serde_json::from_str(&stdout_of(&["schema", "--format", "json"])).expect("the schema is JSON")
}

#[test]
fn committed_schema_and_reference_are_what_the_code_generates() {
    for (format, file) in [
        ("json", "docs/scenario.schema.json"),
        ("markdown", "docs/scenario-format.md"),
    ] {
        let generated = stdout_of(&["schema", "--format", format]);
        let committed = std::fs::read_to_string(repo().join(file)).unwrap_or_default();
        assert!(
            committed == generated,
            "{file} differs from what the code generates; regenerate it with\n  \
             cargo run -p forcenav-cli -- schema --format {format} > {file}"
        );
    }
}

/// Every property schema of the document, with its dotted path (variants of a tagged array
/// named by their tag), for the checks below.
fn properties(schema: &Value) -> Vec<(String, Value, bool)> {
    fn resolve<'a>(root: &'a Value, s: &'a Value) -> &'a Value {
        let mut s = s;
        loop {
            if let Some(r) = s.get("$ref").and_then(Value::as_str) {
                s = &root["definitions"][r.trim_start_matches("#/definitions/")];
            } else if let Some([one]) = s.get("allOf").and_then(Value::as_array).map(Vec::as_slice)
            {
                s = one;
            } else {
                return s;
            }
        }
    }
    fn walk(root: &Value, obj: &Value, path: &str, out: &mut Vec<(String, Value, bool)>) {
        if let Some(alts) = obj.get("oneOf").and_then(Value::as_array) {
            for a in alts {
                let a = resolve(root, a);
                if a.get("properties").is_some() {
                    let tag = a["properties"]["kind"]["const"].as_str().unwrap_or("?");
                    walk(root, a, &format!("{path}(kind={tag})"), out);
                }
            }
            return;
        }
        let Some(props) = obj.get("properties").and_then(Value::as_object) else {
            return;
        };
        let required: Vec<&str> = obj["required"]
            .as_array()
            .into_iter()
            .flatten()
            .filter_map(Value::as_str)
            .collect();
        for (k, p) in props {
            let full = format!("{path}.{k}");
            out.push((full.clone(), p.clone(), required.contains(&k.as_str())));
            let r = resolve(root, p);
            if r.get("properties").is_some() {
                walk(root, r, &full, out);
            } else if let Some(items) = r.get("items") {
                if !full.ends_with(".members") {
                    walk(root, resolve(root, items), &full, out);
                }
            }
        }
    }
    let mut out = Vec::new();
    walk(schema, schema, "", &mut out);
    out
}

#[test]
fn every_key_has_a_meaning_and_a_visible_default() {
    let schema = schema();
    let props = properties(&schema);
    // The sections and the obstacle kinds are all there.
    for key in [
        ".robot.arm.k_vj",
        ".world.stiffness",
        ".world.obstacles(kind=rounded_box).half_extents",
        ".world.obstacles(kind=group).members",
        ".field.known(kind=point).d",
        ".controller.k_f",
        ".sensor.dead_zone_k",
        ".sim.zeno_rate",
    ] {
        assert!(
            props.iter().any(|(p, _, _)| p == key),
            "{key} not in the schema"
        );
    }
    for (path, p, required) in &props {
        let tag = path.ends_with(".kind") && p.get("const").is_some();
        if tag {
            continue;
        }
        let d = p["description"].as_str().unwrap_or("");
        assert!(d.len() > 5, "{path} has no description (a doc comment)");
        assert!(
            *required || p.get("default").is_some() || p.get("x-default-text").is_some(),
            "{path} is optional but shows no default: add #[serde(default = …)] or \
             #[schemars(extend(\"x-default-text\" = …))]"
        );
    }
    // Units are where the doc comment says one: a "(m)" in the text and an x-unit agree.
    for (path, p, _) in &props {
        let d = p["description"].as_str().unwrap_or("");
        if let Some(unit) = p.get("x-unit").and_then(Value::as_str) {
            assert!(
                d.contains(unit),
                "{path}: x-unit {unit} not in its description: {d}"
            );
        }
    }
}

#[test]
fn the_schema_states_the_defaults_the_parser_applies() {
    // A file with only the required keys parses to the documented defaults.
    let schema = schema();
    let src = "name = \"x\"\nstart = [0.0, 0.0]\ngoal = [0.1, 0.1]\n[world]\n";
    let spec = forcenav_sim::Spec::from_toml(src).expect("minimal scenario parses");
    let parsed = serde_json::to_value(&spec).unwrap();
    let mut checked = 0;
    for (path, p, _) in properties(&schema) {
        let Some(default) = p.get("default") else {
            continue;
        };
        if path.contains("(kind=") || path.starts_with(".robot.arm.") {
            continue; // not present in a minimal file
        }
        let mut v = &parsed;
        for seg in path.trim_start_matches('.').split('.') {
            v = &v[seg];
        }
        assert_eq!(v, default, "{path}");
        checked += 1;
    }
    assert!(checked > 50, "only {checked} defaults checked");
}

#[test]
fn show_names_the_reference_on_its_first_line() {
    let s = stdout_of(&["show", "fig05-disk-pi"]);
    assert_eq!(
        s.lines().next(),
        Some("# reference: docs/scenario-format.md")
    );
    assert!(repo().join("docs/scenario-format.md").exists());
    // Still a scenario file: it reads back to the same spec.
    let back = forcenav_sim::Spec::from_toml(&s).expect("show's output parses");
    assert_eq!(back.name, "fig05-disk-pi");
}

#[test]
fn a_missing_key_in_a_group_member_names_the_member_and_its_line() {
    // What went wrong: a member capsule without `b` said "field `world.obstacles[0]`: missing
    // field `b` (line 31, column 1)", the first obstacle's header.
    let d = tmp("missing-b");
    let member = r#"{ kind = "capsule", a = [0.44, 0.55], radius = 0.01 }"#;
    let src = forcenav_sim::scenario::builtin("fig05-disk-pi")
        .unwrap()
        .replace(
            r#"{ kind = "capsule", a = [0.44, 0.55], b = [0.44, 0.66], radius = 0.01 }"#,
            member,
        );
    let line = src[..src.find(member).unwrap()].matches('\n').count() + 1;
    std::fs::write(d.join("bad.toml"), &src).unwrap();
    let o = forcenav(&["validate", "bad.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    for want in [
        "bad.toml".to_string(),
        "field `world.obstacles[1].members[2]`: missing field `b`".to_string(),
        format!("(line {line}, column 3)"),
    ] {
        assert!(e.contains(&want), "`{want}` not in:\n{e}");
    }
    // A disk without `radius` that is the third obstacle: its own header line.
    let third = "[[world.obstacles]]\nkind = \"disk\"\ncenter = [0.1, -0.5]\n\n[field]\n";
    let src = forcenav_sim::scenario::builtin("fig05-disk-pi")
        .unwrap()
        .replacen("[field]\n", third, 1);
    let line = src[..src.find(third).unwrap()].matches('\n').count() + 1;
    std::fs::write(d.join("bad.toml"), &src).unwrap();
    let o = forcenav(&["validate", "bad.toml"], &d);
    assert_eq!(o.status.code(), Some(2));
    let e = String::from_utf8_lossy(&o.stderr);
    for want in [
        "field `world.obstacles[2]`: missing field `radius`".to_string(),
        format!("(line {line}, column 1)"),
    ] {
        assert!(e.contains(&want), "`{want}` not in:\n{e}");
    }
    let _ = std::fs::remove_dir_all(&d);
}
