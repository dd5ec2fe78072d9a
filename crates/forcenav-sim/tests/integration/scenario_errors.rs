//! Issue 15 (scenario files): parse errors inside `[[world.obstacles]]` (an unknown key, a wrong
//! type, a missing required key) name the element and the key
//! (`world.obstacles[1].bogus_key`, `world.obstacles[1].members[2].radius`) at the key's line,
//! or for a missing key the element (`world.obstacles[1].members[2]`: missing field `b`) at
//! its own header or inline table, not the first obstacle's header.
use forcenav_sim::scenario::{builtin, key_at, ScenarioError};
use forcenav_sim::Spec;

/// The field and 1-based line a parse error of `src` points at.
fn parse_error_at(src: &str) -> (String, usize, String) {
    match Spec::from_toml(src) {
        Err(ScenarioError::Parse { message, span }) => {
            let span = span.expect("a parse error has a span");
            let field = key_at(src, span.start).expect("the span names a key");
            let line = src[..span.start].matches('\n').count() + 1;
            (field, line, message)
        }
        other => panic!("expected a parse error, got {other:?}"),
    }
}

fn line_of(src: &str, needle: &str) -> usize {
    let i = src.find(needle).expect("needle in source");
    src[..i].matches('\n').count() + 1
}

#[test]
fn an_unknown_key_in_the_second_obstacle_names_it() {
    let src = builtin("fig05-disk-pi")
        .unwrap()
        .replace("blend = 0.01\n", "blend = 0.01\nbogus_key = 1\n");
    let (field, line, message) = parse_error_at(&src);
    assert_eq!(field, "world.obstacles[1].bogus_key", "{message}");
    assert_eq!(line, line_of(&src, "bogus_key"));
    assert!(message.contains("unknown field `bogus_key`"), "{message}");
}

#[test]
fn an_unknown_key_in_the_first_obstacle_names_it() {
    let src = builtin("fig05-disk-pi").unwrap().replace(
        "center = [0.535, 0.36]\n",
        "center = [0.535, 0.36]\nbogus_key = 1\n",
    );
    let (field, line, _) = parse_error_at(&src);
    assert_eq!(field, "world.obstacles[0].bogus_key");
    assert_eq!(line, line_of(&src, "bogus_key"));
}

#[test]
fn a_wrong_type_in_a_group_member_names_the_member_and_key() {
    let bad = r#"{ kind = "capsule", a = [0.44, 0.55], b = [0.44, 0.66], radius = "x" }"#;
    let src = builtin("fig05-disk-pi").unwrap().replace(
        r#"{ kind = "capsule", a = [0.44, 0.55], b = [0.44, 0.66], radius = 0.01 }"#,
        bad,
    );
    assert!(src.contains(bad));
    let (field, line, message) = parse_error_at(&src);
    assert_eq!(field, "world.obstacles[1].members[2].radius", "{message}");
    assert_eq!(line, line_of(&src, bad));
    assert!(message.contains("invalid type: string \"x\""), "{message}");
}

/// The field, line and message of a parse error of `src`, as `forcenav validate` shows them.
fn missing_key_error(src: &str) -> (String, usize, String) {
    let (field, line, message) = parse_error_at(src);
    assert!(message.starts_with("missing field `"), "{message}");
    (field, line, message)
}

#[test]
fn a_disk_without_radius_names_the_obstacle_and_its_header_line() {
    // What went wrong: a missing required key inside [[world.obstacles]] was reported at
    // `world.obstacles[0]`, the line of the first [[world.obstacles]] header, whichever
    // obstacle lacked it.
    let third = "[[world.obstacles]]\nkind = \"disk\"\ncenter = [0.1, -0.5]\n\n[field]\n";
    let src = builtin("fig05-disk-pi")
        .unwrap()
        .replacen("[field]\n", third, 1);
    let (field, line, message) = missing_key_error(&src);
    assert_eq!(field, "world.obstacles[2]", "{message}");
    assert!(message.contains("missing field `radius`"), "{message}");
    assert_eq!(line, line_of(&src, third));

    // The first obstacle: its own header.
    let src = builtin("fig05-disk-pi")
        .unwrap()
        .replace("radius = 0.035\n", "");
    let (field, line, message) = missing_key_error(&src);
    assert_eq!(field, "world.obstacles[0]", "{message}");
    assert!(message.contains("missing field `radius`"), "{message}");
    assert_eq!(line, line_of(&src, "[[world.obstacles]]"));
}

#[test]
fn a_missing_key_in_the_second_obstacle_names_it_and_its_header_line() {
    let src = builtin("fig05-disk-pi").unwrap().replace(
        "kind = \"group\"\nblend = 0.01\nmembers = [",
        "kind = \"group\"\nblend = 0.01\n",
    );
    // The group lost `members` (and its array is now a stray key): cut the member lines too.
    let cut = src
        .find("  { kind = \"capsule\", a = [0.32, 0.55]")
        .unwrap();
    let end = src[cut..].find("]\n\n").unwrap() + cut + 2;
    let src = format!("{}{}", &src[..cut], &src[end..]);
    let (field, line, message) = missing_key_error(&src);
    assert_eq!(field, "world.obstacles[1]", "{message}\n{src}");
    assert!(message.contains("missing field `members`"), "{message}");
    let second = src.match_indices("[[world.obstacles]]").nth(1).unwrap().0;
    assert_eq!(line, src[..second].matches('\n').count() + 1);
}

#[test]
fn a_member_capsule_without_b_names_the_member_and_its_line() {
    let member = r#"{ kind = "capsule", a = [0.44, 0.55], radius = 0.01 }"#;
    let src = builtin("fig05-disk-pi").unwrap().replace(
        r#"{ kind = "capsule", a = [0.44, 0.55], b = [0.44, 0.66], radius = 0.01 }"#,
        member,
    );
    assert!(src.contains(member));
    let (field, line, message) = missing_key_error(&src);
    assert_eq!(field, "world.obstacles[1].members[2]", "{message}");
    assert!(message.contains("missing field `b`"), "{message}");
    assert_eq!(line, line_of(&src, member));
}

#[test]
fn a_missing_key_in_a_known_obstacle_names_it() {
    let known = r#"{ kind = "disk", center = [0.535, 0.36], d = 0.1 }"#;
    let src = builtin("known-disk-unknown-pi").unwrap().replace(
        r#"{ kind = "disk", center = [0.535, 0.36], radius = 0.035, d = 0.1 }"#,
        known,
    );
    assert!(src.contains(known));
    let (field, line, message) = missing_key_error(&src);
    assert_eq!(field, "field.known[0]", "{message}");
    assert!(message.contains("missing field `radius`"), "{message}");
    assert_eq!(line, line_of(&src, known));
}
