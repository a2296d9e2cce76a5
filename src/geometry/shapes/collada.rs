//! COLLADA (`.dae`) triangle geometry, as RViz and MoveIt read it (assimp's convention): every
//! `<instance_geometry>` of the scene's node tree placed by its nodes' transforms, parent
//! first, and the document scaled by `<asset><unit meter>`; `<up_axis>` is ignored (ROS hand
//! meshes exported `Y_UP` are meant in their written coordinates).
//!
//! Read: `<triangles>`, `<polylist>` and `<polygons>` (polygons fanned into triangles) whose
//! `VERTEX` input names `<vertices>` with a `POSITION` source; node transforms `<matrix>`,
//! `<translate>`, `<rotate>` and `<scale>` in document order; `<instance_node>` from
//! `<library_nodes>`. Everything else (materials, normals, texture coordinates, animation) is
//! skipped. The text is untrusted: every index is checked, node instancing is bounded in depth
//! and in the triangles it produces.

use crate::error::{Error, Result};
use crate::math::{Point3, Real};
use nalgebra::{Matrix4, Vector3 as V3, Vector4};
use std::collections::HashMap;

/// How deep `<node>` and `<instance_node>` may nest.
const MAX_NODE_DEPTH: usize = 64;
/// Triangles one geometry may write (a `<p>` fanned), checked as they are produced.
pub(crate) const MAX_TRIANGLES: usize = 1 << 20;
/// Triangles one document may produce by instancing, at least: a document produces at most
/// this many or twice the triangles its geometries write, whichever is more, checked per
/// instance before it is copied. Instancing then multiplies a small file by at most `2^18`
/// triangles (a shape of about 440 bytes per triangle once built: about 115 MB), and a file
/// of at most 1 MB (at most about 175,000 written triangles) stays under about 160 MB and 0.4 s
/// to load (docs/testing.md).
pub(crate) const MIN_INSTANCED_BUDGET: usize = 1 << 18;
/// Element nesting of COLLADA text, checked before the XML parser (which recurses per level)
/// sees it: the node depth bound plus the document's own levels, with room to spare.
const MAX_XML_DEPTH: usize = 256;
/// The largest `offset` of a primitive's `<input>` (real files use a handful of inputs).
const MAX_INPUT_OFFSET: usize = 1024;
/// Nodes one document may visit (instancing included): a tree of empty instances cannot spin.
const MAX_NODE_VISITS: usize = 1 << 20;

fn bad(reason: impl std::fmt::Display) -> Error {
    Error::InvalidShape {
        reason: format!("Collada file: {reason}"),
    }
}

/// The triangles of a COLLADA document, in metres, in the document's coordinates.
///
/// # Errors
/// [`Error::InvalidShape`] for malformed XML, a missing or inconsistent source, an index out
/// of range, or a document past the node depth or triangle bounds.
pub(crate) fn read(bytes: &[u8]) -> Result<(Vec<Point3>, Vec<[u32; 3]>)> {
    let text = std::str::from_utf8(bytes).map_err(|e| bad(format!("not UTF-8: {e}")))?;
    crate::xml_depth::check(text, MAX_XML_DEPTH, "COLLADA element nesting")?;
    let options = roxmltree::ParsingOptions {
        allow_dtd: false,
        nodes_limit: u32::MAX,
    };
    let doc = roxmltree::Document::parse_with_options(text, options).map_err(bad)?;
    let root = doc.root_element();
    if root.tag_name().name() != "COLLADA" {
        return Err(bad("the root element is not <COLLADA>"));
    }
    let by_id: HashMap<&str, roxmltree::Node<'_, '_>> = root
        .descendants()
        .filter_map(|n| n.attribute("id").map(|id| (id, n)))
        .collect();
    let unit = child(root, "asset")
        .and_then(|a| child(a, "unit"))
        .and_then(|u| u.attribute("meter"))
        .map_or(Ok(1.0), |m| {
            m.trim()
                .parse::<Real>()
                .map_err(|e| bad(format!("<unit meter>: {e}")))
        })?;
    if !(unit.is_finite() && unit > 0.0) {
        return Err(bad(format!("<unit meter=\"{unit}\"> is not a positive length")));
    }
    let scene = child(root, "scene")
        .and_then(|s| child(s, "instance_visual_scene"))
        .and_then(|i| i.attribute("url"))
        .and_then(|u| by_id.get(u.trim_start_matches('#')))
        .copied();
    let mut out = Reader {
        by_id: &by_id,
        geometry: HashMap::new(),
        vertices: Vec::new(),
        triangles: Vec::new(),
        written: 0,
        visits: 0,
    };
    let top = Matrix4::new_scaling(unit);
    match scene {
        Some(vs) => {
            for n in vs.children().filter(|n| n.has_tag_name("node")) {
                out.node(n, &top, 0)?;
            }
        }
        // No scene: every geometry once, untransformed.
        None => {
            for g in root.descendants().filter(|n| n.has_tag_name("geometry")) {
                out.instance(g, &top)?;
            }
        }
    }
    Ok((out.vertices, out.triangles))
}

fn child<'a, 'i>(n: roxmltree::Node<'a, 'i>, name: &str) -> Option<roxmltree::Node<'a, 'i>> {
    n.children().find(|c| c.has_tag_name(name))
}

fn numbers<T: std::str::FromStr>(n: roxmltree::Node<'_, '_>) -> Result<Vec<T>>
where
    T::Err: std::fmt::Display,
{
    n.text()
        .unwrap_or("")
        .split_ascii_whitespace()
        .map(|t| {
            t.parse::<T>()
                .map_err(|e| bad(format!("<{}>: {t:?}: {e}", n.tag_name().name())))
        })
        .collect()
}

/// One geometry's positions and triangles (vertex indices into its positions).
type Mesh = (Vec<[Real; 3]>, Vec<[usize; 3]>);

struct Reader<'d, 'a, 'i> {
    by_id: &'d HashMap<&'a str, roxmltree::Node<'a, 'i>>,
    geometry: HashMap<roxmltree::NodeId, std::rc::Rc<Mesh>>,
    vertices: Vec<Point3>,
    triangles: Vec<[u32; 3]>,
    /// Triangles the document's geometries write (each geometry once).
    written: usize,
    visits: usize,
}

impl<'a, 'i> Reader<'_, 'a, 'i> {
    fn lookup(&self, url: Option<&str>) -> Result<roxmltree::Node<'a, 'i>> {
        let url = url.ok_or_else(|| bad("an instance without url"))?;
        self.by_id
            .get(url.trim_start_matches('#'))
            .copied()
            .ok_or_else(|| bad(format!("no element with id {url:?}")))
    }

    /// A `<node>` under the transform `parent`: its own transforms, then its instances and
    /// child nodes.
    fn node(&mut self, n: roxmltree::Node<'a, 'i>, parent: &Matrix4<Real>, depth: usize) -> Result<()> {
        if depth > MAX_NODE_DEPTH {
            return Err(bad("nodes nested deeper than 64 (or instanced in a cycle)"));
        }
        self.visits += 1;
        if self.visits > MAX_NODE_VISITS {
            return Err(bad("more than 2^20 node instances"));
        }
        let mut m = *parent;
        for c in n.children().filter(roxmltree::Node::is_element) {
            match c.tag_name().name() {
                "matrix" | "translate" | "rotate" | "scale" => m *= transform(c)?,
                _ => {}
            }
        }
        for c in n.children().filter(roxmltree::Node::is_element) {
            match c.tag_name().name() {
                "node" => self.node(c, &m, depth + 1)?,
                "instance_node" => {
                    let target = self.lookup(c.attribute("url"))?;
                    self.node(target, &m, depth + 1)?;
                }
                "instance_geometry" => {
                    let g = self.lookup(c.attribute("url"))?;
                    self.instance(g, &m)?;
                }
                _ => {}
            }
        }
        Ok(())
    }

    /// One instance of a `<geometry>` under `m`.
    fn instance(&mut self, g: roxmltree::Node<'a, 'i>, m: &Matrix4<Real>) -> Result<()> {
        let mesh = match self.geometry.get(&g.id()) {
            Some(mesh) => std::rc::Rc::clone(mesh),
            None => {
                let mesh = std::rc::Rc::new(geometry(g, self)?);
                self.written = self.written.saturating_add(mesh.1.len());
                self.geometry.insert(g.id(), std::rc::Rc::clone(&mesh));
                mesh
            }
        };
        let budget = MIN_INSTANCED_BUDGET.max(self.written.saturating_mul(2));
        if self.triangles.len() + mesh.1.len() > budget {
            return Err(bad(format!(
                "instancing produces more than {budget} triangles (2^18, or twice the {} the document writes)",
                self.written
            )));
        }
        let base = self.vertices.len();
        if base + mesh.0.len() > 3 * budget {
            return Err(bad(format!(
                "instancing produces more than 3 * {budget} vertices"
            )));
        }
        for p in &mesh.0 {
            let w = m * Vector4::new(p[0], p[1], p[2], 1.0);
            if !V3::new(w.x, w.y, w.z).norm().is_finite() {
                // A finite position can overflow under its nodes' transforms and <unit>.
                return Err(bad("a vertex is not finite after its node transforms and <unit>"));
            }
            self.vertices.push(Point3::new(w.x, w.y, w.z));
        }
        for t in &mesh.1 {
            self.triangles.push(t.map(|i| (base + i) as u32));
        }
        Ok(())
    }
}

/// A node transform element as a matrix (column vectors: `p' = M p`).
fn transform(c: roxmltree::Node<'_, '_>) -> Result<Matrix4<Real>> {
    let v: Vec<Real> = numbers(c)?;
    if !v.iter().all(|x| x.is_finite()) {
        return Err(bad(format!("<{}> is not finite", c.tag_name().name())));
    }
    let want = match c.tag_name().name() {
        "matrix" => 16,
        "rotate" => 4,
        _ => 3,
    };
    if v.len() != want {
        return Err(bad(format!("<{}> needs {want} numbers", c.tag_name().name())));
    }
    Ok(match c.tag_name().name() {
        // Row-major, as COLLADA writes it.
        "matrix" => Matrix4::from_row_slice(&v),
        "translate" => Matrix4::new_translation(&V3::new(v[0], v[1], v[2])),
        "scale" => Matrix4::new_nonuniform_scaling(&V3::new(v[0], v[1], v[2])),
        _ => {
            let axis = V3::new(v[0], v[1], v[2]);
            match nalgebra::Unit::try_new(axis, 1e-300) {
                Some(a) => nalgebra::Rotation3::from_axis_angle(&a, v[3].to_radians()).to_homogeneous(),
                None => Matrix4::identity(),
            }
        }
    })
}

/// The positions and triangles of a `<geometry>`'s `<mesh>`.
fn geometry<'a, 'i>(g: roxmltree::Node<'a, 'i>, r: &Reader<'_, 'a, 'i>) -> Result<Mesh> {
    let Some(mesh) = child(g, "mesh") else {
        return Ok((Vec::new(), Vec::new()));
    };
    let mut positions: Vec<[Real; 3]> = Vec::new();
    let mut triangles = Vec::new();
    // Each primitive names its own position source through <vertices>: positions are
    // appended per source once.
    let mut offset_of: HashMap<roxmltree::NodeId, usize> = HashMap::new();
    for prim in mesh.children().filter(roxmltree::Node::is_element) {
        let kind = prim.tag_name().name();
        if !matches!(kind, "triangles" | "polylist" | "polygons") {
            continue;
        }
        let layout = Layout::of(prim, kind, r, &mut positions, &mut offset_of)?;
        layout.triangulate(prim, &mut triangles)?;
    }
    // Only the positions the triangles use: an instance copies these, not a source's unused
    // ones.
    let mut map = vec![usize::MAX; positions.len()];
    let mut used = Vec::new();
    for t in &mut triangles {
        for i in t.iter_mut() {
            if map[*i] == usize::MAX {
                map[*i] = used.len();
                used.push(positions[*i]);
            }
            *i = map[*i];
        }
    }
    Ok((used, triangles))
}

/// How a primitive's `<p>` indexes the mesh's positions: the stride of its interleaved
/// inputs, the VERTEX input's offset, and where its position source starts among the
/// positions (and how many it has).
struct Layout<'k> {
    kind: &'k str,
    stride: usize,
    vertex_offset: usize,
    base: usize,
    count: usize,
}

impl<'k> Layout<'k> {
    /// The layout of primitive `prim` (`kind`), its position source appended to `positions`
    /// once per source.
    fn of<'a, 'i>(
        prim: roxmltree::Node<'a, 'i>,
        kind: &'k str,
        r: &Reader<'_, 'a, 'i>,
        positions: &mut Vec<[Real; 3]>,
        offset_of: &mut HashMap<roxmltree::NodeId, usize>,
    ) -> Result<Self> {
        let inputs: Vec<_> = prim.children().filter(|c| c.has_tag_name("input")).collect();
        let offset = |i: &roxmltree::Node<'_, '_>| -> Result<usize> {
            match i.attribute("offset") {
                None => Ok(0),
                Some(o) => o
                    .trim()
                    .parse::<usize>()
                    .ok()
                    .filter(|&o| o <= MAX_INPUT_OFFSET)
                    .ok_or_else(|| {
                        bad(format!(
                            "<{kind}>: input offset {o:?} is not in 0..={MAX_INPUT_OFFSET}"
                        ))
                    }),
            }
        };
        let mut stride = 1;
        for i in &inputs {
            stride = stride.max(offset(i)? + 1);
        }
        let vertex_input = inputs
            .iter()
            .find(|i| i.attribute("semantic") == Some("VERTEX"))
            .ok_or_else(|| bad(format!("<{kind}> without a VERTEX input")))?;
        let vertices = r.lookup(vertex_input.attribute("source"))?;
        let source = vertices
            .children()
            .find(|c| c.has_tag_name("input") && c.attribute("semantic") == Some("POSITION"))
            .ok_or_else(|| bad("<vertices> without a POSITION input"))?;
        let source = r.lookup(source.attribute("source"))?;
        let base = match offset_of.get(&source.id()) {
            Some(&b) => b,
            None => {
                let b = positions.len();
                positions.extend(position_source(source)?);
                offset_of.insert(source.id(), b);
                b
            }
        };
        Ok(Self {
            kind,
            stride,
            vertex_offset: offset(vertex_input)?,
            base,
            count: positions.len() - base,
        })
    }

    /// The position index of polygon corner `k` of `<p>` list `p`.
    fn corner(&self, k: usize, p: &[usize]) -> Result<usize> {
        let kind = self.kind;
        let i = *k
            .checked_mul(self.stride)
            .and_then(|j| j.checked_add(self.vertex_offset))
            .and_then(|j| p.get(j))
            .ok_or_else(|| bad(format!("<{kind}>: <p> is too short")))?;
        if i >= self.count {
            return Err(bad(format!("<{kind}>: vertex {i} of {}", self.count)));
        }
        Ok(self.base + i)
    }

    /// Fans the polygons of `p` (their sizes in `sizes`) into `triangles`.
    fn fan(
        &self,
        p: &[usize],
        sizes: &mut dyn Iterator<Item = usize>,
        triangles: &mut Vec<[usize; 3]>,
    ) -> Result<()> {
        let mut at = 0;
        for n in sizes {
            if n >= 3 {
                let first = self.corner(at, p)?;
                for k in 1..n - 1 {
                    triangles.push([first, self.corner(at + k, p)?, self.corner(at + k + 1, p)?]);
                    if triangles.len() > MAX_TRIANGLES {
                        return Err(bad("a geometry writes more than 2^20 triangles"));
                    }
                }
            }
            at = at
                .checked_add(n)
                .ok_or_else(|| bad(format!("<{}>: polygon sizes overflow", self.kind)))?;
        }
        Ok(())
    }

    /// The primitive's triangles. Polygon sizes: 3 for triangles, `<vcount>` for polylist, one
    /// `<p>` each for polygons.
    fn triangulate(&self, prim: roxmltree::Node<'_, '_>, triangles: &mut Vec<[usize; 3]>) -> Result<()> {
        match self.kind {
            "triangles" => {
                let p: Vec<usize> = child(prim, "p").map_or(Ok(Vec::new()), numbers)?;
                let n = p.len() / (3 * self.stride);
                self.fan(&p, &mut std::iter::repeat_n(3, n), triangles)
            }
            "polylist" => {
                let p: Vec<usize> = child(prim, "p").map_or(Ok(Vec::new()), numbers)?;
                let vcount: Vec<usize> = child(prim, "vcount").map_or(Ok(Vec::new()), numbers)?;
                self.fan(&p, &mut vcount.into_iter(), triangles)
            }
            _ => {
                for ph in prim.children().filter(|c| c.has_tag_name("p")) {
                    let p: Vec<usize> = numbers(ph)?;
                    self.fan(&p, &mut std::iter::once(p.len() / self.stride), triangles)?;
                }
                Ok(())
            }
        }
    }
}

/// The points of a `<source>`: its `<float_array>` read through its accessor's stride (the
/// first three values of each element are x, y, z).
fn position_source(source: roxmltree::Node<'_, '_>) -> Result<Vec<[Real; 3]>> {
    let array =
        child(source, "float_array").ok_or_else(|| bad("a position <source> without <float_array>"))?;
    let values: Vec<Real> = numbers(array)?;
    let stride = child(source, "technique_common")
        .and_then(|t| child(t, "accessor"))
        .and_then(|a| a.attribute("stride"))
        .and_then(|s| s.parse::<usize>().ok())
        .unwrap_or(3);
    if stride < 3 {
        return Err(bad("a position accessor with stride below 3"));
    }
    if !values.iter().all(|v| v.is_finite()) {
        return Err(bad("a position is not finite"));
    }
    Ok(values.chunks_exact(stride).map(|c| [c[0], c[1], c[2]]).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn doc(unit: &str, nodes: &str) -> String {
        format!(
            r##"<?xml version="1.0"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
<asset><unit meter="{unit}"/><up_axis>Y_UP</up_axis></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="12">1 0 0 0 1 0 0 0 1 2 2 2</float_array>
<technique_common><accessor source="#pa" count="4" stride="3"/></technique_common></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>
<polylist count="1"><input semantic="VERTEX" source="#v" offset="0"/><input semantic="NORMAL" source="#n" offset="1"/>
<vcount>4</vcount><p>0 0 1 0 2 0 3 0</p></polylist>
</mesh></geometry></library_geometries>
<library_nodes><node id="shared"><translate>0 0 7</translate><instance_geometry url="#g"/></node></library_nodes>
<library_visual_scenes><visual_scene id="s">{nodes}</visual_scene></library_visual_scenes>
<scene><instance_visual_scene url="#s"/></scene></COLLADA>"##
        )
    }

    #[test]
    fn nodes_compose_parent_first_and_the_unit_scales_everything() {
        // A: translate 10 along x; its child B: rotate 90 deg about z, then translate 5 along
        // y (COLLADA applies a node's list right to left to the point: p' = R T p).
        let nodes = r##"<node id="A"><translate>10 0 0</translate><node id="B"><rotate>0 0 1 90</rotate><translate>0 5 0</translate><instance_geometry url="#g"/></node></node>"##;
        let world = |p: [Real; 3]| {
            let t = [p[0], p[1] + 5.0, p[2]];
            [-t[1] + 10.0, t[0], t[2]]
        };
        for unit in [1.0, 0.001] {
            let (v, t) = read(doc(&unit.to_string(), nodes).as_bytes()).unwrap();
            let want: Vec<[Real; 3]> = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0], [2.0, 2.0, 2.0]]
                .into_iter()
                .map(|p| world(p).map(|x| x * unit))
                .collect();
            assert_eq!(v.len(), 4);
            for (a, b) in v.iter().zip(&want) {
                assert!(
                    (a.coords - V3::from(*b)).norm() < 1e-12 * unit * 20.0,
                    "{a} vs {b:?}"
                );
            }
            // The quad fanned into two triangles.
            assert_eq!(t, vec![[0, 1, 2], [0, 2, 3]]);
        }
        // <instance_node> from the library, under a matrix (row-major) that scales by 2.
        let inst = r##"<node><matrix>2 0 0 0 0 2 0 0 0 0 2 0 0 0 0 1</matrix><instance_node url="#shared"/></node>"##;
        let (v, _) = read(doc("1", inst).as_bytes()).unwrap();
        assert_eq!(v[0], Point3::new(2.0, 0.0, 14.0));
    }

    #[test]
    fn malformed_documents_are_invalid_shapes() {
        let bad_index = doc("1", r##"<node><instance_geometry url="#g"/></node>"##)
            .replace("<p>0 0 1 0 2 0 3 0</p>", "<p>0 0 1 0 2 0 9 0</p>");
        let cyclic = doc("1", r##"<node id="loop"><instance_node url="#loop"/></node>"##);
        for text in [
            "not xml".to_string(),
            "<robot/>".to_string(),
            bad_index,
            cyclic,
            doc("-1", ""),
            // 2^64 empty instances: stopped by the visit bound.
            doc("1", &format!(
                r##"<node><instance_node url="#l0"/></node></visual_scene></library_visual_scenes><library_nodes>{}<node id="l64"/></library_nodes><library_visual_scenes><visual_scene id="unused">"##,
                (0..64).map(|k| format!(r##"<node id="l{k}"><instance_node url="#l{n}"/><instance_node url="#l{n}"/></node>"##, n = k + 1)).collect::<String>()
            )),
            doc("1", r##"<node><instance_geometry url="#nowhere"/></node>"##),
        ] {
            assert!(matches!(read(text.as_bytes()), Err(Error::InvalidShape { .. })), "{text}");
        }
    }

    /// `n` position triples (a fan around the origin) and one primitive `prim` over them.
    fn mesh_doc(unit: &str, n: usize, prim: &str, nodes: &str) -> String {
        let floats: String = (0..n).map(|k| format!("{} {} 0.5 ", k % 7, k % 5)).collect();
        format!(
            r##"<COLLADA><asset><unit meter="{unit}"/></asset>
<library_geometries><geometry id="g"><mesh>
<source id="p"><float_array id="pa" count="{c}">{floats}</float_array></source>
<vertices id="v"><input semantic="POSITION" source="#p"/></vertices>{prim}
</mesh></geometry></library_geometries>{nodes}</COLLADA>"##,
            c = 3 * n
        )
    }

    /// The fuzzer's cases: each a typed error (or a mesh) before memory or time is spent.
    #[test]
    fn hostile_documents_are_refused_before_they_cost() {
        let invalid = |text: &str| matches!(read(text.as_bytes()), Err(Error::InvalidShape { .. }));
        // An offset of u64::MAX made `max + 1` wrap to a zero stride (a division by zero).
        let huge = r#"offset="18446744073709551615""#;
        let tri = format!(
            r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><input semantic="NORMAL" source="#n" {huge}/><p>0 1 2</p></triangles>"##
        );
        let poly = format!(
            r##"<polygons count="1"><input semantic="VERTEX" source="#v" {huge}/><p>0 1 2</p></polygons>"##
        );
        assert!(invalid(&mesh_doc("1", 3, &tri, "")));
        assert!(invalid(&mesh_doc("1", 3, &poly, "")));
        assert!(invalid(&mesh_doc(
            "1",
            3,
            &tri.replace(huge, r#"offset="x""#),
            ""
        )));
        // Polygon sizes that overflow when summed.
        let sizes = r##"<polylist count="2"><input semantic="VERTEX" source="#v" offset="0"/><vcount>1 18446744073709551615 3</vcount><p>0 1 2</p></polylist>"##;
        assert!(invalid(&mesh_doc("1", 3, sizes, "")));
        // 13 000 nested elements (about 90 KB) overflowed the parser's stack: refused unparsed.
        let deep = format!(
            "<COLLADA>{}{}</COLLADA>",
            "<a>".repeat(13_000),
            "</a>".repeat(13_000)
        );
        assert!(matches!(
            read(deep.as_bytes()),
            Err(Error::TooLarge {
                size: 257,
                limit: 256,
                ..
            })
        ));
        // A unit that overflows the positions.
        let one = r##"<triangles count="1"><input semantic="VERTEX" source="#v" offset="0"/><p>0 1 2</p></triangles>"##;
        assert!(read(mesh_doc("1", 3, one, "").as_bytes()).is_ok());
        assert!(invalid(&mesh_doc("1.797e308", 3, one, "")));
        // 20 000 positions, one triangle, 2^12 instances: each instance copies the three
        // positions its triangle uses, not the 20 000.
        let doubling = |levels: usize| {
            format!(
                r##"<library_nodes>{}<node id="l{levels}"><instance_geometry url="#g"/></node></library_nodes><library_visual_scenes><visual_scene id="s"><node><instance_node url="#l0"/></node></visual_scene></library_visual_scenes><scene><instance_visual_scene url="#s"/></scene>"##,
                (0..levels).map(|k| format!(r##"<node id="l{k}"><instance_node url="#l{n}"/><instance_node url="#l{n}"/></node>"##, n = k + 1)).collect::<String>()
            )
        };
        let (v, t) = read(mesh_doc("1", 20_000, one, &doubling(12)).as_bytes()).unwrap();
        assert_eq!((v.len(), t.len()), (3 << 12, 1 << 12));
        // 2^21 triangles from 16 KB (2^10 triangles, 2^11 instances), and 2^20 from 2^10
        // instances: refused at the budget (2^18 here), instance by instance, before the copies
        // past it are made; 2^8 instances (2^18 triangles) load.
        let many = one.replace("<p>0 1 2</p>", &format!("<p>{}</p>", "0 1 2 ".repeat(1 << 10)));
        for levels in [11, 10, 9] {
            let e = read(mesh_doc("1", 3, &many, &doubling(levels)).as_bytes()).unwrap_err();
            assert!(e.to_string().contains("more than 262144 triangles"), "{e}");
        }
        let (_, t) = read(mesh_doc("1", 3, &many, &doubling(8)).as_bytes()).unwrap();
        assert_eq!(t.len(), 1 << 18);
        // A document that writes many triangles may instance them twice over.
        let big = one.replace("<p>0 1 2</p>", &format!("<p>{}</p>", "0 1 2 ".repeat(1 << 18)));
        let (_, t) = read(mesh_doc("1", 3, &big, &doubling(1)).as_bytes()).unwrap();
        assert_eq!(t.len(), 1 << 19);
        assert!(read(mesh_doc("1", 3, &big, &doubling(2)).as_bytes()).is_err());
    }
}
