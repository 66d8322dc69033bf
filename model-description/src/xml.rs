//! The one XML element tree of the workspace, shared by the modelDescription reader and the
//! SSP reader of `cosim`: elements with their local names, attributes and source offsets
//! (text content is dropped; neither format keeps data in text).
//!
//! Hostile input is bounded: the text may not exceed [`Limits::max_bytes`], elements may not nest
//! deeper than [`Limits::max_depth`], and a document may not hold more than
//! [`Limits::max_elements`] elements. The tree is an arena (one `Vec` of elements, children by
//! index), so building, walking and dropping it never recurse, whatever the input.

use quick_xml::events::{BytesStart, Event};
use quick_xml::{Reader, XmlVersion};

/// Bounds on a document.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Limits {
    /// Largest accepted text, in bytes.
    pub max_bytes: usize,
    /// Deepest accepted nesting (the root element is depth 1).
    pub max_depth: usize,
    /// Most elements accepted in one document.
    pub max_elements: usize,
}

/// Default bounds: 64 MiB of text, 256 levels, 4 million elements. Real modelDescription and
/// SSD files nest fewer than 12 levels; the largest modelDescriptions in the wild are tens of MB.
pub const DEFAULT_LIMITS: Limits = Limits {
    max_bytes: 64 * 1024 * 1024,
    max_depth: 256,
    max_elements: 4_000_000,
};

/// Why a text is not an acceptable XML document. `offset` is a byte offset into the text.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum XmlError {
    /// The text is larger than [`Limits::max_bytes`].
    #[error("the document has {bytes} bytes, more than the limit of {limit}")]
    TooLarge { bytes: usize, limit: usize },
    /// An element nests deeper than [`Limits::max_depth`].
    #[error("elements nest deeper than the limit of {limit} levels (byte {offset})")]
    TooDeep { offset: usize, limit: usize },
    /// More elements than [`Limits::max_elements`].
    #[error("the document has more than the limit of {limit} elements (byte {offset})")]
    TooManyElements { offset: usize, limit: usize },
    /// Not well-formed (or a construct the tree does not accept).
    #[error("{message} (byte {offset})")]
    Malformed { offset: usize, message: String },
}

impl XmlError {
    /// The byte offset the error refers to (0 for a whole-document error).
    pub fn offset(&self) -> usize {
        match self {
            XmlError::TooLarge { .. } => 0,
            XmlError::TooDeep { offset, .. }
            | XmlError::TooManyElements { offset, .. }
            | XmlError::Malformed { offset, .. } => *offset,
        }
    }

    /// The message without the position (which every error but [`XmlError::TooLarge`] ends
    /// with).
    pub fn message(&self) -> String {
        let text = self.to_string();
        match self {
            XmlError::TooLarge { .. } => text,
            _ => text[..text.rfind(" (byte ").expect("a position")].to_string(),
        }
    }
}

struct ElementData {
    name: String,
    attributes: Vec<(String, String)>,
    children: Vec<usize>,
    offset: usize,
}

/// A parsed document: its elements in document order, the root first.
pub struct Document {
    elements: Vec<ElementData>,
}

impl std::fmt::Debug for Document {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "Document({} elements)", self.elements.len())
    }
}

/// One element of a [`Document`].
#[derive(Clone, Copy)]
pub struct Element<'d> {
    document: &'d Document,
    index: usize,
}

impl std::fmt::Debug for Element<'_> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "<{}> at byte {}", self.name(), self.offset())
    }
}

impl<'d> Element<'d> {
    fn data(&self) -> &'d ElementData {
        &self.document.elements[self.index]
    }

    /// The local name (namespace prefix removed).
    pub fn name(&self) -> &'d str {
        &self.data().name
    }

    /// Byte offset of the element's `<` in the text.
    pub fn offset(&self) -> usize {
        self.data().offset
    }

    /// The value of the attribute with this local name, normalized, if present.
    pub fn attr(&self, name: &str) -> Option<&'d str> {
        self.data()
            .attributes
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    /// The child elements, in document order.
    pub fn children(&self) -> impl Iterator<Item = Element<'d>> + 'd {
        let document = self.document;
        self.data()
            .children
            .iter()
            .map(move |&index| Element { document, index })
    }

    /// The child elements with this local name.
    pub fn children_named<'n>(&self, name: &'n str) -> impl Iterator<Item = Element<'d>> + 'n
    where
        'd: 'n,
    {
        self.children().filter(move |c| c.name() == name)
    }

    /// The first child element with this local name.
    pub fn child(&self, name: &str) -> Option<Element<'d>> {
        self.children().find(|c| c.name() == name)
    }
}

impl Document {
    /// Parses `text` within the default [`Limits`].
    pub fn parse(text: &str) -> Result<Document, XmlError> {
        Self::parse_with(text, &DEFAULT_LIMITS)
    }

    /// Parses `text` within `limits`.
    pub fn parse_with(text: &str, limits: &Limits) -> Result<Document, XmlError> {
        if text.len() > limits.max_bytes {
            return Err(XmlError::TooLarge {
                bytes: text.len(),
                limit: limits.max_bytes,
            });
        }
        let mut reader = Reader::from_str(text);
        let mut elements: Vec<ElementData> = Vec::new();
        // Indices of the open elements, innermost last.
        let mut open: Vec<usize> = Vec::new();
        loop {
            let (offset, event) = next_event(&mut reader)?;
            let (start, is_empty) = match event {
                Event::Start(start) => (start, false),
                Event::Empty(start) => (start, true),
                Event::End(_) => {
                    open.pop();
                    continue;
                }
                Event::Text(t) => {
                    if open.is_empty() && !t.trim().is_empty() {
                        return Err(malformed(offset, "text outside the root element"));
                    }
                    continue;
                }
                Event::Eof => break,
                _ => continue,
            };
            // Nothing open but an element read: the root is closed.
            if open.is_empty() && !elements.is_empty() {
                let name = start.local_name();
                let message = format!("a second root element <{}>", name.as_ref());
                return Err(malformed(offset, message));
            }
            if open.len() >= limits.max_depth {
                return Err(XmlError::TooDeep {
                    offset,
                    limit: limits.max_depth,
                });
            }
            if elements.len() >= limits.max_elements {
                return Err(XmlError::TooManyElements {
                    offset,
                    limit: limits.max_elements,
                });
            }
            let index = elements.len();
            elements.push(element_data(&start, offset)?);
            if let Some(&parent) = open.last() {
                elements[parent].children.push(index);
            }
            if !is_empty {
                open.push(index);
            }
        }
        if let Some(&innermost) = open.last() {
            let name = &elements[innermost].name;
            let message = format!("unexpected end of document: <{name}> is not closed");
            return Err(malformed(text.len(), message));
        }
        if elements.is_empty() {
            return Err(malformed(text.len(), NO_ROOT));
        }
        Ok(Document { elements })
    }

    /// The root element.
    pub fn root(&self) -> Element<'_> {
        Element {
            document: self,
            index: 0,
        }
    }
}

const NO_ROOT: &str = "the document has no root element";

/// A [`XmlError::Malformed`] at `offset`.
fn malformed(offset: usize, message: impl ToString) -> XmlError {
    XmlError::Malformed {
        offset,
        message: message.to_string(),
    }
}

/// The next event of `reader` with the byte offset it starts at.
fn next_event<'t>(reader: &mut Reader<&'t [u8]>) -> Result<(usize, Event<'t>), XmlError> {
    let offset = reader.buffer_position() as usize;
    let event = reader.read_event();
    let event = event.map_err(|e| malformed(reader.error_position() as usize, e))?;
    Ok((offset, event))
}

fn element_data(start: &BytesStart<'_>, offset: usize) -> Result<ElementData, XmlError> {
    let mut attributes = Vec::new();
    for attribute in start.attributes() {
        let attribute = attribute.map_err(|e| malformed(offset, e))?;
        let value = attribute
            .normalized_value(XmlVersion::Explicit1_0)
            .map_err(|e| malformed(offset, e))?;
        attributes.push((
            attribute.key.local_name().as_ref().to_string(),
            value.into_owned(),
        ));
    }
    Ok(ElementData {
        name: start.local_name().as_ref().to_string(),
        attributes,
        children: Vec::new(),
        offset,
    })
}

/// Decodes raw file bytes as UTF-8 text, with or without a byte-order mark.
pub fn text_of(bytes: &[u8]) -> Result<&str, std::str::Utf8Error> {
    let bytes = bytes.strip_prefix(b"\xEF\xBB\xBF").unwrap_or(bytes);
    std::str::from_utf8(bytes)
}

/// The value of one attribute of the root element, reading no further than the root's start
/// tag (e.g. `fmiVersion`, to choose a reader before parsing the whole document).
pub fn root_attribute(bytes: &[u8], name: &str) -> Result<Option<String>, XmlError> {
    let text =
        text_of(bytes).map_err(|e| malformed(e.valid_up_to(), format!("not valid UTF-8: {e}")))?;
    let mut reader = Reader::from_str(text);
    loop {
        match next_event(&mut reader)? {
            (offset, Event::Start(start) | Event::Empty(start)) => {
                let data = element_data(&start, offset)?;
                return Ok(data
                    .attributes
                    .into_iter()
                    .find(|(k, _)| k == name)
                    .map(|(_, v)| v));
            }
            (offset, Event::Eof) => return Err(malformed(offset, NO_ROOT)),
            _ => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builds_the_tree_with_local_names_and_offsets() {
        let text = r#"<?xml version="1.0"?>
<a:root xmlns:a="urn:x" a:k="v &amp; w"><b/><c n="1"><d/></c><b n="2"/></a:root>"#;
        let doc = Document::parse(text).unwrap();
        let root = doc.root();
        assert_eq!(root.name(), "root");
        assert_eq!(root.attr("k"), Some("v & w"));
        assert_eq!(root.offset(), text.find("<a:root").unwrap());
        let names: Vec<_> = root.children().map(|c| c.name()).collect();
        assert_eq!(names, ["b", "c", "b"]);
        assert_eq!(root.children_named("b").count(), 2);
        assert_eq!(root.child("c").unwrap().child("d").unwrap().name(), "d");
        assert_eq!(
            root.children_named("b").nth(1).unwrap().attr("n"),
            Some("2")
        );
    }

    #[test]
    fn depth_size_and_count_are_bounded_without_recursion() {
        // 150,000 levels: far past any stack if built, walked or dropped recursively.
        let deep = "<a>".repeat(150_000) + &"</a>".repeat(150_000);
        let err = Document::parse(&deep).unwrap_err();
        assert_eq!(
            err,
            XmlError::TooDeep {
                offset: 256 * 3,
                limit: 256
            }
        );
        // Within a raised depth limit the tree is built and dropped iteratively.
        let limits = Limits {
            max_depth: 200_000,
            ..DEFAULT_LIMITS
        };
        let doc = Document::parse_with(&deep, &limits).unwrap();
        assert_eq!(doc.root().children().count(), 1);
        drop(doc);
        let small = Limits {
            max_bytes: 10,
            ..DEFAULT_LIMITS
        };
        assert_eq!(
            Document::parse_with("<a>          </a>", &small).unwrap_err(),
            XmlError::TooLarge {
                bytes: 17,
                limit: 10
            }
        );
        let few = Limits {
            max_elements: 2,
            ..DEFAULT_LIMITS
        };
        assert!(matches!(
            Document::parse_with("<a><b/><c/></a>", &few),
            Err(XmlError::TooManyElements { limit: 2, .. })
        ));
    }

    #[test]
    fn malformed_documents_are_errors() {
        for (text, needle) in [
            ("", "no root element"),
            ("<a>", "is not closed"),
            ("<a/><b/>", "second root"),
            ("<a></a>x", "text outside"),
            ("<a><b></a>", "b"),
        ] {
            let err = Document::parse(text).unwrap_err().to_string();
            assert!(err.contains(needle), "{text:?}: {err}");
        }
    }

    #[test]
    fn reads_one_root_attribute() {
        let text = b"\xEF\xBB\xBF<?xml version=\"1.0\"?><!-- c --><fmiModelDescription fmiVersion=\"3.0\"><x/>";
        assert_eq!(
            root_attribute(text, "fmiVersion").unwrap(),
            Some("3.0".into())
        );
        assert_eq!(root_attribute(text, "guid").unwrap(), None);
        assert!(root_attribute(b"", "x").is_err());
    }
}
