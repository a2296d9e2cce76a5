//! The URDF text before `urdf-rs` reads it: nesting depth, and what xacro would still have to
//! expand.

use crate::error::{Result, UrdfReason};

/// Whether an element is xacro's: its namespace URI names xacro (`http://www.ros.org/wiki/xacro`,
/// `http://ros.org/wiki/xacro`, `http://wiki.ros.org/xacro`, any other spelling with the word),
/// or its prefix is `xacro` whatever the URI.
fn is_xacro(node: &roxmltree::Node<'_, '_>) -> bool {
    node.tag_name().namespace().is_some_and(|ns| {
        ns.to_ascii_lowercase().contains("xacro") || node.lookup_prefix(ns) == Some("xacro")
    })
}

/// Refuses XML nested deeper than [`crate::limits::MAX_URDF_DEPTH`] before a parser sees it
/// (the XML deserializer recurses per level, and a URDF is a few levels deep).
pub(super) fn check_depth(text: &str) -> Result<()> {
    crate::xml_depth::check(text, crate::limits::MAX_URDF_DEPTH, "URDF element nesting")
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
        if is_xacro(&node) {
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
    use crate::Error;

    fn reason(text: &str) -> Option<UrdfReason> {
        match check_expanded(text) {
            Ok(()) => None,
            Err(Error::Urdf { reason }) => Some(reason),
            Err(e) => panic!("{e}"),
        }
    }

    /// Any namespace URI that names xacro, or the `xacro` prefix on any URI, is xacro.
    #[test]
    fn every_xacro_namespace_and_the_prefix_are_recognised() {
        for ns in [
            "http://wiki.ros.org/xacro",
            "https://github.com/ros/xacro",
            "http://www.ros.org/wiki/Xacro",
            "urn:example:macros",
        ] {
            let text = format!(
                "<robot xmlns:xacro=\"{ns}\" name=\"r\">\n<link name=\"a\"/>\n<xacro:include filename=\"f.xacro\"/>\n</robot>"
            );
            assert_eq!(
                reason(&text),
                Some(UrdfReason::Xacro {
                    element: "xacro:include".into(),
                    line: 3
                }),
                "{ns}"
            );
        }
        // Another prefix on another URI is not xacro.
        let other =
            "<robot xmlns:g=\"http://example.com/gazebo\" name=\"r\"><link name=\"a\"><g:x/></link></robot>";
        assert_eq!(reason(other), None);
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
