//! The nesting depth of untrusted XML text, checked before a recursive parser sees it (URDF
//! and COLLADA): a light scan, no parse.

use crate::error::{Error, Result, Subject};

/// Refuses `text` when its elements nest deeper than `limit`, as [`Error::TooLarge`] about
/// `what`. Comments, CDATA, processing instructions, declarations and quoted attribute values
/// are skipped.
pub(crate) fn check(text: &str, limit: usize, what: &'static str) -> Result<()> {
    let b = text.as_bytes();
    let (mut i, mut depth) = (0usize, 0usize);
    let find = |from: usize, pat: &[u8]| {
        b[from.min(b.len())..]
            .windows(pat.len())
            .position(|w| w == pat)
            .map(|p| from + p + pat.len())
    };
    while i < b.len() {
        if b[i] != b'<' {
            i += 1;
            continue;
        }
        match b.get(i + 1) {
            Some(b'!') if b[i..].starts_with(b"<!--") => i = find(i + 4, b"-->").unwrap_or(b.len()),
            Some(b'!') if b[i..].starts_with(b"<![CDATA[") => i = find(i + 9, b"]]>").unwrap_or(b.len()),
            Some(b'!') | Some(b'?') => i = find(i + 2, b">").unwrap_or(b.len()),
            Some(b'/') => {
                depth = depth.saturating_sub(1);
                i = find(i + 2, b">").unwrap_or(b.len());
            }
            _ => {
                let j = tag_end(b, i + 1);
                if j > 0 && b.get(j - 1) != Some(&b'/') {
                    depth += 1;
                    if depth > limit {
                        return Err(Error::TooLarge {
                            what: Subject::Named(what),
                            size: depth as u64,
                            limit: limit as u64,
                        });
                    }
                }
                i = j + 1;
            }
        }
    }
    Ok(())
}

/// The index of an opening tag's `>` outside quotes (or the text's end).
fn tag_end(b: &[u8], mut j: usize) -> usize {
    let mut quote = None;
    while j < b.len() {
        match (quote, b[j]) {
            (None, b'"' | b'\'') => quote = Some(b[j]),
            (Some(q), c) if c == q => quote = None,
            (None, b'>') => break,
            _ => {}
        }
        j += 1;
    }
    j
}
