//! Bounds on a URDF document before it reaches the URDF parser, whose XML readers recurse once
//! per nesting level (a deep document would overflow the stack): a streaming pass (quick-xml)
//! checks the size, the nesting depth and the number of elements, and that the text is XML.

use quick_xml::events::Event;
use quick_xml::Reader;

use crate::error::{Error, Result};

/// Largest URDF text [bytes].
pub const MAX_URDF_BYTES: usize = 64 << 20;
/// Deepest nesting of elements (a URDF needs 5: robot, link, inertial, inertia).
pub const MAX_URDF_DEPTH: usize = 64;
/// Most elements of a URDF.
pub const MAX_URDF_ELEMENTS: usize = 1_000_000;

/// Checks `xml` against the bounds above; the error names the bound and the byte where it broke.
pub(super) fn check(xml: &str) -> Result<()> {
    if xml.len() > MAX_URDF_BYTES {
        return Err(Error::invalid("urdf", format!("is {} bytes, at most {MAX_URDF_BYTES} are read", xml.len())));
    }
    let mut reader = Reader::from_str(xml);
    let (mut depth, mut elements) = (0usize, 0usize);
    loop {
        let at = reader.buffer_position();
        match reader.read_event() {
            Ok(Event::Start(_)) => {
                depth += 1;
                elements += 1;
                if depth > MAX_URDF_DEPTH {
                    return Err(Error::invalid(
                        "urdf",
                        format!("elements nest deeper than {MAX_URDF_DEPTH} levels (at byte {at})"),
                    ));
                }
            }
            Ok(Event::Empty(_)) => elements += 1,
            Ok(Event::End(_)) => depth = depth.saturating_sub(1),
            Ok(Event::Eof) => return Ok(()),
            Ok(_) => {}
            Err(e) => {
                // One line of at most 200 characters: the parser quotes the document's own text.
                let message: String =
                    e.to_string().chars().take(200).map(|c| if c.is_control() { ' ' } else { c }).collect();
                return Err(Error::invalid(
                    "urdf",
                    format!("not a valid URDF: not XML at byte {}: {message}", reader.error_position()),
                ));
            }
        }
        if elements > MAX_URDF_ELEMENTS {
            return Err(Error::invalid("urdf", format!("has more than {MAX_URDF_ELEMENTS} elements")));
        }
    }
}

/// Attributes of URDF elements that hold numbers (one or more, space separated).
const NUMERIC: &[&str] = &[
    "value",
    "ixx",
    "ixy",
    "ixz",
    "iyy",
    "iyz",
    "izz",
    "xyz",
    "rpy",
    "quat_xyzw",
    "lower",
    "upper",
    "effort",
    "velocity",
    "damping",
    "friction",
    "multiplier",
    "offset",
    "radius",
    "length",
    "size",
    "scale",
];

/// Where the first number of the URDF that is not one is: `link `l1`: <mass value="abc">`, for
/// the message of a parser that only says "invalid float literal".
pub(super) fn bad_number(xml: &str) -> Option<String> {
    let mut reader = Reader::from_str(xml);
    // The innermost enclosing <link> or <joint>, as `link `name``.
    let mut owners: Vec<Option<String>> = Vec::new();
    loop {
        let (element, empty) = match reader.read_event().ok()? {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                owners.pop();
                continue;
            }
            Event::Eof => return None,
            _ => continue,
        };
        let tag = String::from_utf8_lossy(element.local_name().as_ref()).into_owned();
        let mut owner = None;
        for attr in element.attributes().flatten() {
            let key = String::from_utf8_lossy(attr.key.local_name().as_ref()).into_owned();
            let Ok(value) = attr.unescape_value() else { continue };
            if key == "name" && (tag == "link" || tag == "joint") {
                owner = Some(format!("{tag} `{}`", shorten(&value)));
            }
            if NUMERIC.contains(&key.as_str()) && value.split_whitespace().any(|v| v.parse::<f64>().is_err()) {
                let within = owner.clone().or_else(|| owners.iter().rev().flatten().next().cloned());
                let place = within.map_or(String::new(), |o| format!("{o}: "));
                return Some(format!("{place}<{tag} {key}=\"{}\"> is not a number", shorten(&value)));
            }
        }
        if !empty {
            owners.push(owner);
        }
    }
}

/// At most 40 characters of `text`.
fn shorten(text: &str) -> String {
    match text.char_indices().nth(40) {
        Some((end, _)) => format!("{}...", &text[..end]),
        None => text.to_string(),
    }
}
