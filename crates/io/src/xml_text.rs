//! Just enough of XML and base64 to read and rewrite the `<DataArray>` elements of a VTK XML
//! file: start tags with their attributes, element bounds, entity escapes, base64 that may
//! come as several padded chunks back to back (as VTK writes compressed data).

/// Attribute `(name, value)` pairs of one start tag, values unescaped.
pub(crate) type Attrs = Vec<(String, String)>;

pub(crate) fn lookup<'a>(attrs: &'a Attrs, key: &str) -> Option<&'a str> {
    attrs
        .iter()
        .find(|(k, _)| k == key)
        .map(|(_, v)| v.as_str())
}

/// The start tag at `at` (which points at `<`): its attributes, where its content begins, and
/// whether it closes itself (`<.../>`).
pub(crate) fn start_tag(text: &[u8], at: usize) -> Option<(Attrs, usize, bool)> {
    let close = find(text, b">", at)?;
    let inner = &text[at + 1..close];
    let self_closing = inner.ends_with(b"/");
    Some((attributes(inner), close + 1, self_closing))
}

/// Whether the tag name starting at `at` (pointing at `<`) is exactly `open` (e.g. `<Lines`),
/// not a longer name that starts the same way.
pub(crate) fn name_ends(text: &[u8], at: usize, open: &[u8]) -> bool {
    text.get(at + open.len())
        .is_some_and(|&b| b"> \t\r\n/".contains(&b))
}

/// The next element named by `open` (e.g. `<FieldData`) from `from` on, as the byte range of
/// the whole element: start tag, content and end tag.
pub(crate) fn next_element(text: &[u8], open: &[u8], from: usize) -> Option<(usize, usize)> {
    let mut pos = from;
    loop {
        let at = find(text, open, pos)?;
        if !name_ends(text, at, open) {
            pos = at + 1;
            continue;
        }
        let (_, body, self_closing) = start_tag(text, at)?;
        if self_closing {
            return Some((at, body));
        }
        let mut close = b"</".to_vec();
        close.extend_from_slice(&open[1..]);
        let end_tag = find(text, &close, body)?;
        let end = find(text, b">", end_tag)? + 1;
        return Some((at, end));
    }
}

fn attributes(inner: &[u8]) -> Attrs {
    let s = String::from_utf8_lossy(inner);
    let mut rest = s.trim_start_matches(|c: char| !c.is_whitespace());
    let mut out = Vec::new();
    while let Some(eq) = rest.find('=') {
        let key = rest[..eq].trim().to_string();
        let after = rest[eq + 1..].trim_start();
        let Some(quote) = after.chars().next().filter(|&c| c == '"' || c == '\'') else {
            break;
        };
        let Some(len) = after[1..].find(quote) else {
            break;
        };
        out.push((key, unescape(&after[1..1 + len])));
        rest = &after[len + 2..];
    }
    out
}

fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// `s` made safe inside a double-quoted attribute value.
pub(crate) fn escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A start tag `<name a="v" ...>` with values escaped.
pub(crate) fn tag(name: &str, attrs: &Attrs) -> String {
    let mut out = format!("<{name}");
    for (k, v) in attrs {
        out.push_str(&format!(" {k}=\"{}\"", escape(v)));
    }
    out.push('>');
    out
}

pub(crate) fn find(haystack: &[u8], needle: &[u8], from: usize) -> Option<usize> {
    haystack
        .get(from..)?
        .windows(needle.len())
        .position(|w| w == needle)
        .map(|p| p + from)
}

/// The first `want` bytes encoded by the base64 text `b64`; whitespace is skipped and padding
/// ends a chunk, after which the next chunk continues the byte stream. `None` if the text
/// runs out first or holds a character outside base64.
pub(crate) fn base64_prefix(b64: &[u8], want: usize) -> Option<Vec<u8>> {
    let mut out = Vec::with_capacity(want.min(b64.len()));
    let mut quad = [0u8; 4];
    let mut n = 0;
    for &c in b64 {
        if out.len() >= want {
            break;
        }
        if c.is_ascii_whitespace() {
            continue;
        }
        if c == b'=' {
            emit(&quad, n, &mut out);
            n = 0;
            continue;
        }
        quad[n] = base64_value(c)?;
        n += 1;
        if n == 4 {
            emit(&quad, 4, &mut out);
            n = 0;
        }
    }
    emit(&quad, n, &mut out);
    if out.len() < want {
        return None;
    }
    out.truncate(want);
    Some(out)
}

/// The `n - 1` bytes that `n` (2 to 4) base64 digits carry.
fn emit(quad: &[u8; 4], n: usize, out: &mut Vec<u8>) {
    let bytes = [
        (quad[0] << 2) | (quad[1] >> 4),
        (quad[1] << 4) | (quad[2] >> 2),
        (quad[2] << 6) | quad[3],
    ];
    if n >= 2 {
        out.extend_from_slice(&bytes[..n - 1]);
    }
}

fn base64_value(c: u8) -> Option<u8> {
    Some(match c {
        b'A'..=b'Z' => c - b'A',
        b'a'..=b'z' => c - b'a' + 26,
        b'0'..=b'9' => c - b'0' + 52,
        b'+' => 62,
        b'/' => 63,
        _ => return None,
    })
}

/// Standard padded base64 of `bytes`.
pub(crate) fn base64_encode(bytes: &[u8]) -> String {
    const DIGITS: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            *chunk.get(1).unwrap_or(&0),
            *chunk.get(2).unwrap_or(&0),
        ];
        let v = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(char::from(DIGITS[(v >> (18 - 6 * k)) as usize & 63]));
            } else {
                out.push('=');
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_round_trips_every_length() {
        for n in 0..20u8 {
            let bytes: Vec<u8> = (0..n).map(|i| i.wrapping_mul(97) ^ 0xA5).collect();
            let text = base64_encode(&bytes);
            assert_eq!(text.len() % 4, 0);
            assert_eq!(
                base64_prefix(text.as_bytes(), bytes.len()),
                Some(bytes.clone())
            );
            assert_eq!(base64_prefix(text.as_bytes(), bytes.len() + 1), None);
        }
        assert_eq!(
            base64_encode(b"any carnal pleas"),
            "YW55IGNhcm5hbCBwbGVhcw=="
        );
    }

    #[test]
    fn base64_reads_padded_chunks_back_to_back_and_skips_whitespace() {
        let text = format!("{}\n  {}", base64_encode(b"head"), base64_encode(b"data!"));
        assert_eq!(base64_prefix(text.as_bytes(), 9).unwrap(), b"headdata!");
        assert_eq!(base64_prefix(b"AA*A", 1), None);
    }

    #[test]
    fn attributes_are_unescaped_and_escaped() {
        let text = br#"<DataArray type="Float64" Name='a &amp; &lt;b&gt;' format = "ascii">"#;
        let (attrs, body, self_closing) = start_tag(text, 0).unwrap();
        assert_eq!(lookup(&attrs, "Name"), Some("a & <b>"));
        assert_eq!(lookup(&attrs, "format"), Some("ascii"));
        assert_eq!((body, self_closing), (text.len(), false));
        assert_eq!(
            tag("X", &attrs),
            r#"<X type="Float64" Name="a &amp; &lt;b&gt;" format="ascii">"#
        );
    }

    #[test]
    fn elements_are_found_by_exact_name() {
        let text = b"<PointDataX/><PointData a=\"1\"><b/></PointData><PointData/>";
        let first = next_element(text, b"<PointData", 0).unwrap();
        assert_eq!(
            &text[first.0..first.1],
            b"<PointData a=\"1\"><b/></PointData>"
        );
        let second = next_element(text, b"<PointData", first.1).unwrap();
        assert_eq!(&text[second.0..second.1], b"<PointData/>");
    }
}
