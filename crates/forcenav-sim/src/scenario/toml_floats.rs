//! Shorter float literals in TOML written by `toml::to_string`: `1e-9` for `0.000000001`,
//! `1e10` for `10000000000.0` (see [`shorten_floats`]).
//!
//! What it is not: a TOML parser; it rewrites float tokens in value position and leaves
//! strings, comments, keys, integers and datetimes as they are.

/// How many characters longer than the exponent form the decimal form may be and still be
/// kept: `1000.0` (6) stays against `1e3` (3), `10000.0` becomes `1e4`.
const DECIMAL_SLACK: usize = 3;

/// `text` with every float value written in the shorter of its decimal form (as `toml`
/// wrote it) and its exponent form (Rust's `{:e}`, the shortest digits that read back to the
/// same `f64`): the decimal form is kept on a tie and whenever it is at most three
/// characters longer, so `10.0`, `1000.0` and `0.00001` stay while `10000000000.0` becomes
/// `1e10` and `0.000000001` becomes `1e-9`. Only tokens in value position (after `=`, `[` or
/// `,`, outside strings and comments, followed by a delimiter and not by `=`) that contain
/// `.` or an exponent and read back to a finite `f64` are touched; the exponent form is used
/// only when it reads back to the same `f64`.
pub(crate) fn shorten_floats(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    // The last non-blank byte written outside strings and comments.
    let mut prev = b'\n';
    while i < b.len() {
        let c = b[i];
        match c {
            b'"' | b'\'' => {
                let end = string_end(b, i);
                out.push_str(&text[i..end]);
                prev = c;
                i = end;
            }
            b'#' => {
                let end = text[i..].find('\n').map_or(b.len(), |n| i + n);
                out.push_str(&text[i..end]);
                i = end;
            }
            c if c.is_ascii_digit() || c == b'-' || c == b'+' => {
                let end = i + text[i..]
                    .find(|ch: char| {
                        !(ch.is_ascii_alphanumeric() || matches!(ch, '.' | '_' | '+' | '-'))
                    })
                    .unwrap_or(text.len() - i);
                let token = &text[i..end];
                let value_pos = matches!(prev, b'=' | b'[' | b',');
                let next = text[end..].trim_start_matches([' ', '\t']).bytes().next();
                let delimited =
                    matches!(next, None | Some(b'\n' | b'\r' | b',' | b']' | b'}' | b'#'));
                if value_pos && delimited {
                    out.push_str(&shorter(token));
                } else {
                    out.push_str(token);
                }
                prev = b[end - 1];
                i = end;
            }
            _ => {
                let ch = text[i..].chars().next().expect("i is on a char boundary");
                out.push(ch);
                if !ch.is_whitespace() {
                    prev = if ch.is_ascii() { ch as u8 } else { b'x' };
                }
                i += ch.len_utf8();
            }
        }
    }
    out
}

/// The byte after the string (basic, literal, or their multi-line forms) starting at `i`.
fn string_end(b: &[u8], i: usize) -> usize {
    let q = b[i];
    let multi = b.len() >= i + 3 && b[i + 1] == q && b[i + 2] == q;
    let mut j = if multi { i + 3 } else { i + 1 };
    while j < b.len() {
        if q == b'"' && b[j] == b'\\' {
            j += 2;
            continue;
        }
        if b[j] == q {
            if !multi {
                return j + 1;
            }
            if b.len() >= j + 3 && b[j + 1] == q && b[j + 2] == q {
                // Up to two more quotes may close a multi-line string ("""a"""").
                let mut k = j + 3;
                while k < b.len() && k < j + 5 && b[k] == q {
                    k += 1;
                }
                return k;
            }
        }
        j += 1;
    }
    b.len()
}

/// The shorter form of float token `token` (see [`shorten_floats`]), or `token` itself.
fn shorter(token: &str) -> String {
    let is_float = token.contains(['.', 'e', 'E']);
    let Ok(x) = token.replace('_', "").parse::<f64>() else {
        return token.to_string();
    };
    if !is_float || !x.is_finite() {
        return token.to_string();
    }
    let exp = format!("{x:e}");
    if exp.parse::<f64>().ok() == Some(x) && exp.len() + DECIMAL_SLACK < token.len() {
        exp
    } else {
        token.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::shorten_floats;

    #[test]
    fn long_floats_take_the_exponent_form() {
        let src = "a = 0.000000001\nb = 10000000000.0\nc = 10.0\nd = 1000.0\ne = [10000.0, -0.00000015, -0.0000015]\nf = { g = 0.000001 }\n";
        assert_eq!(
            shorten_floats(src),
            "a = 1e-9\nb = 1e10\nc = 10.0\nd = 1000.0\ne = [1e4, -1.5e-7, -0.0000015]\nf = { g = 1e-6 }\n"
        );
    }

    #[test]
    fn strings_comments_keys_integers_and_dates_are_kept() {
        let src = "s = \"0.000000001\"\nl = '10000000000.0'\nm = \"\"\"\n0.000000001\"\"\"\n# 0.000000001\n10000000000.0 = 1\ni = 10000000000\nt = 1979-05-27T00:32:00.000000001Z\n";
        assert_eq!(shorten_floats(src), src);
    }
}
