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
                let message: String = e.to_string().chars().take(200).collect();
                return Err(Error::invalid("urdf", format!("not valid XML at byte {}: {message}", reader.error_position())));
            }
        }
        if elements > MAX_URDF_ELEMENTS {
            return Err(Error::invalid("urdf", format!("has more than {MAX_URDF_ELEMENTS} elements")));
        }
    }
}
