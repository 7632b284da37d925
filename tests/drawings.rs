//! The part drawings (plots/<part>.svg): each is well-formed XML on an A4-landscape
//! sheet with three views and a title block, its overall dimensions are the sizes of
//! the STL beside it (read here from the STL's bytes, not from the compiler's mesh),
//! its extension lines sit that many millimetres times the scale apart, and a module's
//! chamber and window ordinates are the positions the module's dimensions give.

mod common;

use common::{build, root};
use quick_xml::events::Event;
use snakec_core::design::Body;
use snakec_core::model::Instance;
use snakec_geometry::bellows::ModuleGeometry;
use std::collections::HashMap;
use std::path::Path;

/// One XML element: its name, attributes, own text and children (indices).
struct Node {
    name: String,
    attrs: HashMap<String, String>,
    text: String,
    children: Vec<usize>,
}

/// A small DOM over quick-xml's events; panics on malformed XML.
struct Doc {
    nodes: Vec<Node>,
}

impl Doc {
    fn parse(xml: &str) -> Doc {
        let mut reader = quick_xml::Reader::from_str(xml);
        let mut nodes: Vec<Node> = Vec::new();
        let mut stack: Vec<usize> = Vec::new();
        let open = |e: &quick_xml::events::BytesStart, nodes: &mut Vec<Node>, stack: &[usize]| {
            let attrs = e
                .attributes()
                .map(|a| {
                    let a = a.expect("attribute");
                    (String::from_utf8(a.key.as_ref().to_vec()).unwrap(), a.unescape_value().unwrap().to_string())
                })
                .collect();
            let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
            nodes.push(Node { name, attrs, text: String::new(), children: Vec::new() });
            let i = nodes.len() - 1;
            if let Some(&p) = stack.last() {
                nodes[p].children.push(i);
            }
            i
        };
        loop {
            match reader.read_event().expect("well-formed XML") {
                Event::Start(e) => {
                    let i = open(&e, &mut nodes, &stack);
                    stack.push(i);
                }
                Event::Empty(e) => {
                    open(&e, &mut nodes, &stack);
                }
                Event::End(_) => {
                    stack.pop().expect("balanced tags");
                }
                Event::Text(t) => {
                    if let Some(&p) = stack.last() {
                        nodes[p].text.push_str(&t.decode().unwrap());
                    }
                }
                Event::GeneralRef(r) => {
                    let name = r.decode().unwrap().to_string();
                    let c = match name.as_str() {
                        "amp" => "&",
                        "lt" => "<",
                        "gt" => ">",
                        "quot" => "\"",
                        "apos" => "'",
                        other => panic!("unknown entity {other}"),
                    };
                    if let Some(&p) = stack.last() {
                        nodes[p].text.push_str(c);
                    }
                }
                Event::Eof => break,
                _ => {}
            }
        }
        assert!(stack.is_empty(), "unclosed elements");
        Doc { nodes }
    }

    fn by_id(&self, id: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.attrs.get("id").map(String::as_str) == Some(id))
    }

    fn ids_with_prefix(&self, prefix: &str) -> Vec<usize> {
        (0..self.nodes.len())
            .filter(|&i| self.nodes[i].attrs.get("id").is_some_and(|v| v.starts_with(prefix)))
            .collect()
    }

    /// The element and all below it, depth first.
    fn below(&self, i: usize) -> Vec<usize> {
        let mut out = vec![i];
        for &c in &self.nodes[i].children {
            out.extend(self.below(c));
        }
        out
    }

    /// The text of the first <text> at or below an element.
    fn text(&self, i: usize) -> String {
        self.below(i)
            .into_iter()
            .find(|&j| self.nodes[j].name == "text")
            .map(|j| self.nodes[j].text.clone())
            .unwrap_or_default()
    }

    fn attr(&self, i: usize, k: &str) -> f64 {
        self.nodes[i].attrs.get(k).unwrap_or_else(|| panic!("no {k}")).parse().unwrap()
    }

    /// The number a dimension group prints.
    fn number(&self, id: &str) -> f64 {
        let i = self.by_id(id).unwrap_or_else(|| panic!("no {id}"));
        let t = self.text(i);
        t.parse().unwrap_or_else(|_| panic!("{id} prints {t:?}, not a number"))
    }

    /// The paper coordinates (x1, y1) of a dimension's two extension lines.
    fn extension_lines(&self, id: &str) -> Vec<[f64; 2]> {
        let i = self.by_id(id).unwrap();
        self.below(i)
            .into_iter()
            .filter(|&j| {
                self.nodes[j].name == "line" && self.nodes[j].attrs.get("class").map(String::as_str) == Some("x")
            })
            .map(|j| [self.attr(j, "x1"), self.attr(j, "y1")])
            .collect()
    }
}

/// The bounding box of a binary STL, read from its bytes: an 80-byte header, a
/// triangle count, then 50 bytes per triangle (normal, three corners, attribute).
fn stl_bbox(bytes: &[u8]) -> ([f64; 3], [f64; 3]) {
    let n = u32::from_le_bytes(bytes[80..84].try_into().unwrap()) as usize;
    assert_eq!(bytes.len(), 84 + 50 * n, "binary STL length");
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for t in 0..n {
        let base = 84 + 50 * t + 12;
        for k in 0..9 {
            let at = base + 4 * k;
            let v = f32::from_le_bytes(bytes[at..at + 4].try_into().unwrap()) as f64;
            lo[k % 3] = lo[k % 3].min(v);
            hi[k % 3] = hi[k % 3].max(v);
        }
    }
    (lo, hi)
}

fn instance(design: &str) -> Instance {
    let path = root().join("designs").join(format!("{design}.toml"));
    let mut sources = snakec_core::diag::Sources::default();
    let file = sources.add(path.display().to_string(), std::fs::read_to_string(&path).unwrap());
    let (inst, diags) = snakec_core::check(&sources, file, &[]);
    inst.unwrap_or_else(|| panic!("{design} does not check: {diags:?}"))
}

/// A printed number (0.01 mm) against a size: within the rounding, and the f32 of the STL.
fn close(printed: f64, want: f64, what: &str) {
    assert!((printed - want).abs() < 0.0101, "{what}: prints {printed}, want {want:.4}");
}

fn check_sheet(dir: &Path, design: &str, part: &str) -> Doc {
    let svg_path = dir.join("plots").join(format!("{part}.svg"));
    let svg = std::fs::read_to_string(&svg_path).unwrap_or_else(|_| panic!("{design}: no drawing of {part}"));
    assert!(svg.len() < 200_000, "{design}/{part}: drawing is {} bytes", svg.len());
    let doc = Doc::parse(&svg);
    let root = &doc.nodes[0];
    assert_eq!(root.name, "svg");
    assert_eq!(root.attrs["width"], "297mm", "{part}: not an A4-landscape sheet in mm");
    assert_eq!(root.attrs["height"], "210mm");
    assert_eq!(root.attrs["viewBox"], "0 0 297 210", "{part}: user units are not mm");
    assert!(doc.nodes.iter().any(|n| n.name == "desc" && n.text.contains("third-angle")), "{part}: no <desc>");
    for view in ["view-top", "view-side", "view-end"] {
        let v = doc.by_id(view).unwrap_or_else(|| panic!("{design}/{part}: no {view}"));
        let drawn = doc.below(v).into_iter().any(|j| {
            doc.nodes[j].name == "path"
                && doc.nodes[j].attrs.get("class").map(String::as_str) == Some("v")
                && doc.nodes[j].attrs.get("d").is_some_and(|d| d.len() > 10)
        });
        assert!(drawn, "{design}/{part}: {view} has no visible edges");
    }
    let tb = |id: &str| doc.by_id(id).map(|i| doc.nodes[i].text.clone()).unwrap_or_else(|| panic!("{part}: no {id}"));
    assert!(doc.by_id("title-block").is_some(), "{part}: no title block");
    assert_eq!(tb("tb-part"), part);
    assert_eq!(tb("tb-robot"), design);
    assert_eq!(tb("tb-units"), "mm");
    assert_eq!(tb("tb-source"), "snakec");
    assert!(!tb("tb-material").is_empty() && !tb("tb-what").is_empty(), "{part}: material or description missing");
    if part.starts_with("mold-") {
        assert!(tb("tb-material").starts_with("PLA (mold)"), "{part}: mold material {}", tb("tb-material"));
    }
    let scale = tb("tb-scale");
    assert!(["5:1", "2:1", "1:1", "1:2", "1:5", "1:10"].contains(&scale.as_str()), "{part}: scale {scale}");

    // The overall sizes, against the STL's own bounding box.
    let (lo, hi) = stl_bbox(&std::fs::read(dir.join("meshes").join(format!("{part}.stl"))).unwrap());
    let (a, b) = scale.split_once(':').unwrap();
    let s: f64 = a.parse::<f64>().unwrap() / b.parse::<f64>().unwrap();
    for (id, axis, paper) in [("dim-length", 0, 0), ("dim-width", 1, 1), ("dim-height", 2, 1)] {
        let want = hi[axis] - lo[axis];
        close(doc.number(id), want, &format!("{design}/{part} {id}"));
        // The extension lines are the size apart on paper, at the sheet's scale.
        let ext = doc.extension_lines(id);
        assert_eq!(ext.len(), 2, "{part} {id}: extension lines");
        let apart = (ext[0][paper] - ext[1][paper]).abs();
        assert!((apart - want * s).abs() < 0.03, "{part} {id}: {apart} mm on paper for {want} mm at {scale}");
    }
    doc
}

#[test]
fn every_part_has_a_three_view_drawing_with_its_sizes() {
    for design in ["snake6", "spiral6", "arm2"] {
        let dir = build(&root().join(format!("designs/{design}.toml")), &format!("drawings-{design}"));
        let mut parts: Vec<String> = std::fs::read_dir(dir.join("meshes"))
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "stl"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().to_string())
            .collect();
        parts.sort();
        assert!(parts.len() >= 6, "{design}: {parts:?}");
        for part in parts {
            check_sheet(&dir, design, &part);
        }
    }
}

#[test]
fn module_drawings_dimension_chambers_and_windows_from_the_design() {
    let inst = instance("snake6");
    let Body::Planar(p) = &inst.design.body else { panic!("snake6 is planar") };
    let g = ModuleGeometry::from_design(p);
    let rows = inst.routing.clone().expect("snake6 has a routing");
    let dir = build(&root().join("designs/snake6.toml"), "drawings-modules");
    let ordinals = ["1st", "2nd", "3rd", "4th"];
    for (k, row) in rows.iter().enumerate() {
        let part = format!("module-{}", ordinals[k]);
        let doc = check_sheet(&dir, "snake6", &part);
        let chambers_of = |i: usize| -> Vec<usize> {
            doc.nodes[i].attrs["data-chambers"].split_whitespace().map(|c| c.parse().unwrap()).collect()
        };
        assert_eq!(doc.number("dim-datum"), 0.0);
        // Each chamber's two ends along the length.
        for (c, &(side, seg)) in g.layout.iter().enumerate() {
            let xs: Vec<f64> = g.chamber_outline(side, seg).iter().map(|q| q[0]).collect();
            let (x0, x1) = (
                xs.iter().cloned().fold(f64::INFINITY, f64::min),
                xs.iter().cloned().fold(f64::NEG_INFINITY, f64::max),
            );
            for (end, want) in [("start", x0), ("end", x1)] {
                let id = format!("dim-chamber-s{}-{end}", seg + 1);
                close(doc.number(&id), want, &format!("{part} {id}"));
                assert!(
                    chambers_of(doc.by_id(&id).unwrap()).contains(&(c + 1)),
                    "{part} {id} misses chamber {}",
                    c + 1
                );
            }
        }
        // Each window's centre along the length, from the routing row.
        let dims = doc.ids_with_prefix("dim-window-");
        let windows = g.windows(row);
        for w in &windows {
            let found = dims.iter().any(|&i| {
                let printed: f64 = doc.text(i).parse().unwrap();
                chambers_of(i).contains(&w.chamber) && (printed - w.at[0]).abs() < 0.0101
            });
            assert!(found, "{part}: no ordinate {} for chamber {}'s window", w.at[0], w.chamber);
            let label = format!("C{}·P{}", w.chamber, w.path);
            assert!(doc.nodes.iter().any(|n| n.name == "text" && n.text == label), "{part}: no label {label}");
        }
        let mut xs: Vec<i64> = windows.iter().map(|w| (w.at[0] * 100.0).round() as i64).collect();
        xs.sort();
        xs.dedup();
        assert_eq!(dims.len(), xs.len(), "{part}: one window ordinate per window position");
    }
}
