//! Issue 15 (scenario files): parse errors inside `[[world.obstacles]]` name the element and
//! the key (`world.obstacles[1].bogus_key`, `world.obstacles[1].members[2].radius`) at the
//! key's line, not the first obstacle's header.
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
