//! Finding a field of a scene in its RON text, so that errors found after parsing (a value
//! out of range, a block outside the tank, a probe outside the domain) carry the file, line
//! and column like syntax errors do.
//!
//! Paths are the ones errors use: `resolution.dx`, `blocks[0].max`, `viscosity.alpha`
//! (a model or enum variant name in the text, `Artificial(...)`, is stepped into), and
//! `time_step.Adaptive.safety` (a variant named in the path is matched against the text). A
//! field left at its default is not in the text: the nearest enclosing field is returned.

/// A byte span of the text.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Span {
    start: usize,
    end: usize,
}

/// Byte offsets of the significant characters of `text`, with comments and strings blanked.
fn significant(text: &str) -> Vec<u8> {
    let b = text.as_bytes();
    let mut out = b.to_vec();
    let mut i = 0;
    while i < b.len() {
        if b[i] == b'/' && b.get(i + 1) == Some(&b'/') {
            while i < b.len() && b[i] != b'\n' {
                out[i] = b' ';
                i += 1;
            }
        } else if b[i] == b'/' && b.get(i + 1) == Some(&b'*') {
            while i < b.len() && !(b[i] == b'*' && b.get(i + 1) == Some(&b'/')) {
                if b[i] != b'\n' {
                    out[i] = b' ';
                }
                i += 1;
            }
            for c in out.iter_mut().take((i + 2).min(b.len())).skip(i) {
                *c = b' ';
            }
            i += 2;
        } else if b[i] == b'"' {
            i += 1;
            while i < b.len() && b[i] != b'"' {
                if b[i] == b'\\' {
                    out[i] = b' ';
                    i += 1;
                }
                if i < b.len() {
                    out[i] = b' ';
                }
                i += 1;
            }
            i += 1;
        } else {
            i += 1;
        }
    }
    out
}

fn is_ident(c: u8) -> bool {
    c.is_ascii_alphanumeric() || c == b'_'
}

fn skip_ws(s: &[u8], mut i: usize, end: usize) -> usize {
    while i < end && s[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The matching close bracket of the open bracket at `i`.
fn close_of(s: &[u8], i: usize, end: usize) -> usize {
    let mut depth = 0i32;
    for (k, &c) in s.iter().enumerate().take(end).skip(i) {
        match c {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                depth -= 1;
                if depth == 0 {
                    return k;
                }
            }
            _ => {}
        }
    }
    end
}

/// The extent of the value starting at `i`: up to the next comma or close at its level.
fn value_span(s: &[u8], i: usize, end: usize) -> Span {
    let start = skip_ws(s, i, end);
    let mut depth = 0i32;
    let mut k = start;
    while k < end {
        match s[k] {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => {
                if depth == 0 {
                    break;
                }
                depth -= 1;
            }
            b',' if depth == 0 => break,
            _ => {}
        }
        k += 1;
    }
    Span { start, end: k }
}

/// The inside of a bracketed value, stepping over a leading identifier (`Name(...)`).
fn inside(s: &[u8], v: Span) -> Option<Span> {
    let mut i = skip_ws(s, v.start, v.end);
    while i < v.end && is_ident(s[i]) {
        i += 1;
    }
    i = skip_ws(s, i, v.end);
    if i < v.end && matches!(s[i], b'(' | b'[' | b'{') {
        let close = close_of(s, i, v.end);
        return Some(Span {
            start: i + 1,
            end: close,
        });
    }
    None
}

/// The value of `field: value` directly inside `region`.
fn field(s: &[u8], region: Span, name: &str) -> Option<(usize, Span)> {
    let mut depth = 0i32;
    let mut k = region.start;
    while k < region.end {
        match s[k] {
            b'(' | b'[' | b'{' => depth += 1,
            b')' | b']' | b'}' => depth -= 1,
            c if depth == 0 && is_ident(c) && (k == 0 || !is_ident(s[k - 1])) => {
                let mut e = k;
                while e < region.end && is_ident(s[e]) {
                    e += 1;
                }
                let colon = skip_ws(s, e, region.end);
                if &s[k..e] == name.as_bytes() && colon < region.end && s[colon] == b':' {
                    return Some((k, value_span(s, colon + 1, region.end)));
                }
                k = e;
                continue;
            }
            _ => {}
        }
        k += 1;
    }
    None
}

/// The `index`-th element directly inside `region`.
fn element(s: &[u8], region: Span, index: usize) -> Option<Span> {
    let mut i = region.start;
    for _ in 0..index {
        let v = value_span(s, i, region.end);
        if v.end >= region.end {
            return None;
        }
        i = v.end + 1;
    }
    let v = value_span(s, i, region.end);
    (v.start < v.end).then_some(v)
}

fn segments(path: &str) -> Vec<(String, Option<usize>)> {
    path.split('.')
        .map(|seg| match seg.split_once('[') {
            Some((name, rest)) => (name.to_string(), rest.trim_end_matches(']').parse().ok()),
            None => (seg.to_string(), None),
        })
        .collect()
}

/// Byte offset of `path` in `text`, or of its nearest enclosing field that is written there.
fn locate_offset(text: &str, path: &str) -> Option<usize> {
    let s = significant(text);
    let mut region = inside(&s, value_span(&s, 0, s.len()))?;
    let mut found = None;
    for (name, index) in segments(path) {
        let Some((at, value)) = field(&s, region, &name) else {
            return found;
        };
        found = Some(at);
        let mut value = value;
        if let Some(i) = index {
            let list = inside(&s, value)?;
            value = element(&s, list, i)?;
            found = Some(value.start);
        }
        match inside(&s, value) {
            Some(next) => region = next,
            None => return found,
        }
    }
    found
}

/// 1-based line and column of `path` in `text` (see the module documentation).
pub fn locate(text: &str, path: &str) -> Option<(usize, usize)> {
    let mut offset = locate_offset(text, &strip_variants(path))?;
    offset = offset.min(text.len());
    let before = &text[..offset];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    Some((line, col))
}

/// Drops path segments that name enum variants (`time_step.Adaptive.safety` becomes
/// `time_step.safety`): the text steps into a variant's parentheses anyway.
fn strip_variants(path: &str) -> String {
    path.split('.')
        .filter(|seg| !seg.chars().next().is_some_and(|c| c.is_ascii_uppercase()))
        .collect::<Vec<_>>()
        .join(".")
}

#[cfg(test)]
mod tests {
    use super::locate;

    const TEXT: &str = "// a scene\n(\n    resolution: (dx: -0.01, h_factor: 1.4),\n    blocks: [\n        Box(min: [0.0, 0.0], max: [0.5, 0.3]),\n        Box(min: [1.0, 0.0], max: [9.0, 0.3]),\n    ],\n    time_step: Adaptive(safety: 2.0),\n    viscosity: Artificial(alpha: 3.0), // \"alpha: 1\"\n    name: \"dx: 5\",\n)\n";

    #[test]
    fn fields_are_found_at_their_line_and_column() {
        assert_eq!(locate(TEXT, "resolution.dx"), Some((3, 18)));
        assert_eq!(locate(TEXT, "resolution.h_factor"), Some((3, 29)));
        assert_eq!(locate(TEXT, "blocks[1]"), Some((6, 9)));
        assert_eq!(locate(TEXT, "blocks[1].max"), Some((6, 30)));
        assert_eq!(locate(TEXT, "time_step.Adaptive.safety"), Some((8, 25)));
        assert_eq!(locate(TEXT, "viscosity.alpha"), Some((9, 27)));
    }

    #[test]
    fn a_defaulted_field_points_at_its_parent() {
        assert_eq!(locate(TEXT, "viscosity.beta"), Some((9, 5)));
        assert_eq!(locate(TEXT, "end_time"), None);
    }
}
