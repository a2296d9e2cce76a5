//! `<include file>`: the included file's root content (`<mujoco>` or `<mujocoinclude>`) spliced
//! where the element stands, as MuJoCo does, before anything else is read.
//!
//! Paths resolve against the including file's directory (MuJoCo 3 and later) and must stay
//! inside the directory the caller allows ([`crate::urdf::UrdfOptions::mesh_dir`], else the
//! main file's directory), lexically and as opened, unless
//! [`crate::urdf::UrdfOptions::allow_outside_paths`]; nesting is at most [`MAX_DEPTH`] deep, no
//! file includes itself through any chain, and all files together stay within
//! [`crate::limits::MAX_URDF_BYTES`].

use super::bad;
use crate::error::{check_size, Result, Subject};
use std::path::{Component, Path, PathBuf};

/// The deepest chain of includes read.
pub const MAX_DEPTH: usize = 8;

/// Where included files may come from.
pub(super) struct Files {
    /// The directory paths must stay inside (`None`: includes are refused).
    pub(super) root: Option<PathBuf>,
    /// Allow paths outside `root`.
    pub(super) allow_outside: bool,
}

/// The state of one expansion: the chain of files being read and the bytes read so far.
pub(super) struct Expansion<'f> {
    files: &'f Files,
    chain: Vec<PathBuf>,
    bytes: u64,
}

impl<'f> Expansion<'f> {
    pub(super) fn new(files: &'f Files, text_len: usize) -> Self {
        Self {
            files,
            chain: Vec::new(),
            bytes: text_len as u64,
        }
    }

    /// `text` (read from a file in `dir`, or given with `dir` the base) with every `<include>`
    /// replaced by its file's content, recursively.
    pub(super) fn expand(&mut self, text: &str, dir: &Path) -> Result<String> {
        if !text.contains("include") {
            return Ok(text.to_string());
        }
        let doc = roxmltree::Document::parse(text).map_err(|e| bad(format!("malformed XML: {e}")))?;
        let includes: Vec<_> = doc.descendants().filter(|n| n.has_tag_name("include")).collect();
        if includes.is_empty() {
            return Ok(text.to_string());
        }
        if self.chain.len() >= MAX_DEPTH {
            return Err(bad(format!(
                "<include> nested more than {MAX_DEPTH} deep (a cycle?)"
            )));
        }
        let mut out = String::with_capacity(text.len());
        let mut at = 0;
        for inc in includes {
            let Some(file) = inc.attribute("file") else {
                return Err(bad("<include> without a file".into()));
            };
            if inc.children().any(|c| c.is_element()) {
                return Err(bad(format!("<include file=\"{file}\"> has children")));
            }
            let (path, content) = self.read(dir, file)?;
            let sub_dir = path.parent().map_or_else(|| dir.to_path_buf(), Path::to_path_buf);
            self.chain.push(path);
            let expanded = self.expand(&content, &sub_dir)?;
            self.chain.pop();
            let r = inc.range();
            out.push_str(&text[at..r.start]);
            out.push_str(inner(&expanded, file)?);
            at = r.end;
        }
        out.push_str(&text[at..]);
        check_size(
            Subject::Named("MJCF text with its includes (bytes)"),
            out.len() as u64,
            crate::limits::MAX_URDF_BYTES,
        )?;
        Ok(out)
    }

    /// The path and text of `file` named in a file of `dir`, checked against the path rules.
    fn read(&mut self, dir: &Path, file: &str) -> Result<(PathBuf, String)> {
        let err = |why: &str| bad(format!("<include file=\"{file}\">: {why}"));
        let Some(root) = &self.files.root else {
            return Err(err(
                "MJCF text without a directory cannot include files (read the file, or give a mesh_dir)",
            ));
        };
        let joined = normalize(&std::path::absolute(dir.join(file))?);
        let root_abs = normalize(&std::path::absolute(root)?);
        if !self.files.allow_outside && (Path::new(file).is_absolute() || !joined.starts_with(&root_abs)) {
            return Err(err("the path leaves the directory files may come from"));
        }
        let opened = crate::files::open(
            &joined,
            Subject::Named("MJCF included file (bytes)"),
            crate::limits::MAX_URDF_BYTES,
        )?;
        if !self.files.allow_outside && !opened.resolved.starts_with(root.canonicalize()?) {
            return Err(err(
                "the path leaves the directory files may come from through a link",
            ));
        }
        if self.chain.contains(&opened.resolved) {
            return Err(err("the file includes itself"));
        }
        let resolved = opened.resolved.clone();
        let bytes = opened.read()?;
        self.bytes = self.bytes.saturating_add(bytes.len() as u64);
        check_size(
            Subject::Named("MJCF files with their includes (bytes)"),
            self.bytes,
            crate::limits::MAX_URDF_BYTES,
        )?;
        let text = String::from_utf8(bytes).map_err(|_| err("not UTF-8"))?;
        crate::xml_depth::check(&text, crate::limits::MAX_URDF_DEPTH, "MJCF nesting depth")?;
        Ok((resolved, text))
    }
}

/// The content of `text`'s root element (`<mujoco>` or `<mujocoinclude>`), without its tags.
fn inner<'t>(text: &'t str, file: &str) -> Result<&'t str> {
    let doc = roxmltree::Document::parse(text)
        .map_err(|e| bad(format!("<include file=\"{file}\">: malformed XML: {e}")))?;
    let root = doc.root_element();
    let tag = root.tag_name().name();
    if tag != "mujoco" && tag != "mujocoinclude" {
        return Err(bad(format!(
            "<include file=\"{file}\">: the root element is <{tag}>, not <mujoco> or <mujocoinclude>"
        )));
    }
    let (Some(first), Some(last)) = (root.first_child(), root.last_child()) else {
        return Ok("");
    };
    Ok(&text[first.range().start..last.range().end])
}

/// `p` with `.` and `..` resolved lexically (a `..` at the top is kept).
pub(super) fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            Component::CurDir => {}
            Component::ParentDir => {
                if !out.pop() {
                    out.push("..");
                }
            }
            c => out.push(c),
        }
    }
    out
}
