//! The URDF text before `urdf-rs` reads it: nesting depth, and what xacro would still have to
//! expand.

use crate::error::{Error, Result, Subject, UrdfReason};

/// The xacro namespaces in use (ROS 1 wrote both).
const XACRO_NAMESPACES: [&str; 2] = ["http://www.ros.org/wiki/xacro", "http://ros.org/wiki/xacro"];

/// Refuses XML nested deeper than [`crate::limits::MAX_URDF_DEPTH`] before a parser sees it
/// (the XML deserializer recurses per level, and a URDF is a few levels deep). A light scan:
/// comments, processing instructions, declarations and quoted attribute values are skipped.
pub(super) fn check_depth(text: &str) -> Result<()> {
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
                    if depth > crate::limits::MAX_URDF_DEPTH {
                        return Err(Error::TooLarge {
                            what: Subject::Named("URDF element nesting"),
                            size: depth as u64,
                            limit: crate::limits::MAX_URDF_DEPTH as u64,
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

/// Refuses what xacro would still have to expand: an element in the xacro namespace
/// (`xacro:macro`, `xacro:include`, `xacro:property`, a macro call, ...) or a `${...}` or
/// `$(...)` substitution in an attribute value. Comments, the `xmlns:xacro` declaration and
/// the word in text are fine. The error names the element and its line.
///
/// The text is parsed as XML (without a DTD); malformed XML is [`UrdfReason::Malformed`] with
/// its line.
pub(super) fn check_expanded(text: &str) -> Result<()> {
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: u32::MAX,
    };
    let doc = match roxmltree::Document::parse_with_options(text, options) {
        Ok(doc) => doc,
        Err(roxmltree::Error::UnknownNamespace(prefix, pos)) if prefix == "xacro" => {
            return Err(UrdfReason::Xacro {
                element: format!("xacro:{}", name_at(text, pos)),
                line: pos.row,
            }
            .into());
        }
        Err(e) => {
            return Err(UrdfReason::Malformed {
                line: e.pos().row,
                message: e.to_string(),
            }
            .into())
        }
    };
    for node in doc.descendants().filter(roxmltree::Node::is_element) {
        let line = doc.text_pos_at(node.range().start).row;
        let tag = node.tag_name();
        if tag.namespace().is_some_and(|ns| XACRO_NAMESPACES.contains(&ns)) {
            return Err(UrdfReason::Xacro {
                element: format!("xacro:{}", tag.name()),
                line,
            }
            .into());
        }
        for a in node.attributes() {
            if a.value().contains("${") || a.value().contains("$(") {
                return Err(UrdfReason::XacroSubstitution {
                    element: tag.name().to_string(),
                    attribute: a.name().to_string(),
                    line,
                }
                .into());
            }
        }
    }
    Ok(())
}

/// The local name of the element whose prefix starts at `pos` (for the error message).
fn name_at(text: &str, pos: roxmltree::TextPos) -> String {
    let line = text.lines().nth(pos.row.saturating_sub(1) as usize).unwrap_or("");
    let rest = line
        .char_indices()
        .nth(pos.col.saturating_sub(1) as usize)
        .map_or("", |(i, _)| &line[i..]);
    let rest = rest.trim_start_matches('<');
    let rest = rest.strip_prefix("xacro:").unwrap_or(rest);
    rest.chars()
        .take_while(|c| c.is_alphanumeric() || matches!(c, '_' | '-' | '.'))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn reason(text: &str) -> Option<UrdfReason> {
        match check_expanded(text) {
            Ok(()) => None,
            Err(Error::Urdf { reason }) => Some(reason),
            Err(e) => panic!("{e}"),
        }
    }

    #[test]
    fn comments_declarations_and_text_are_expanded_xml() {
        let ok = r#"<?xml version="1.0"?>
<robot xmlns:xacro="http://www.ros.org/wiki/xacro" name="r">
  <!-- <xacro:macro name="finger" params="prefix"> ${prefix} </xacro:macro> -->
  <link name="a"><visual>xacro: the word in text</visual></link>
</robot>"#;
        assert_eq!(reason(ok), None);
    }

    #[test]
    fn xacro_elements_and_substitutions_are_named_with_their_line() {
        let text = "<robot xmlns:xacro=\"http://www.ros.org/wiki/xacro\" name=\"r\">\n<link name=\"a\"/>\n<xacro:finger prefix=\"index\"/>\n</robot>";
        assert_eq!(
            reason(text),
            Some(UrdfReason::Xacro {
                element: "xacro:finger".into(),
                line: 3
            })
        );
        let old = "<robot xmlns:xacro=\"http://ros.org/wiki/xacro\" name=\"r\">\n\n<xacro:include filename=\"f.xacro\"/></robot>";
        assert_eq!(
            reason(old),
            Some(UrdfReason::Xacro {
                element: "xacro:include".into(),
                line: 3
            })
        );
        // An undeclared prefix: the parser stops there, and the element is still named.
        let undeclared = "<robot name=\"r\">\n  <xacro:property name=\"l\" value=\"1\"/></robot>";
        assert_eq!(
            reason(undeclared),
            Some(UrdfReason::Xacro {
                element: "xacro:property".into(),
                line: 2
            })
        );
        for sub in ["${length / 2}", "$(find hand)/meshes/a.stl"] {
            let text = format!("<robot name=\"r\">\n<link name=\"a\">\n<collision><geometry><box size=\"{sub}\"/></geometry></collision></link></robot>");
            assert_eq!(
                reason(&text),
                Some(UrdfReason::XacroSubstitution {
                    element: "box".into(),
                    attribute: "size".into(),
                    line: 3
                })
            );
        }
    }

    #[test]
    fn malformed_xml_has_a_line() {
        match reason("<robot name=\"r\">\n<link name=\"a\">\n</robot>") {
            Some(UrdfReason::Malformed { line, .. }) => assert_eq!(line, 3),
            r => panic!("{r:?}"),
        }
    }
}
