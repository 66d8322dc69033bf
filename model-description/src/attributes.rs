//! Building blocks of both readers (FMI 2.0 and 3.0): typed attribute values and an element
//! wrapper that turns a missing or unparsable attribute into an [`Error`] naming the element,
//! the attribute and the position.

use crate::common::Attributes;
use crate::error::{Error, Position};
use crate::xml::{Document, Element as Node, XmlError};

/// An XML syntax error of `text` as this crate's [`Error`], with line and column.
pub(crate) fn xml_error(text: &str, error: XmlError) -> Error {
    Error::Xml {
        position: Position::of_offset(text, error.offset()),
        message: error.message(),
    }
}

/// Parses `text` into the crate's bounded element tree and hands its root, which must be
/// `<fmiModelDescription>`, to `read`.
pub(crate) fn read_document<T>(
    text: &str,
    read: impl FnOnce(&Element<'_>) -> Result<T, Error>,
) -> Result<T, Error> {
    let document = Document::parse(text).map_err(|e| xml_error(text, e))?;
    let root = document.root();
    if root.name() != "fmiModelDescription" {
        return Err(Error::WrongRoot {
            found: root.name().to_string(),
            position: Position::of_offset(text, root.offset()),
        });
    }
    let label = "<fmiModelDescription>".to_string();
    read(&Element {
        node: root,
        text,
        label,
    })
}

/// The text of a `modelDescription.xml` as stored in an FMU archive: UTF-8, with or without a
/// byte-order mark.
pub(crate) fn document_text(bytes: &[u8]) -> Result<&str, Error> {
    crate::xml::text_of(bytes).map_err(|e| Error::Encoding {
        message: e.to_string(),
    })
}

/// A value that can be read from an attribute.
pub(crate) trait AttributeValue: Sized {
    /// What a valid value looks like, for the error message.
    fn expected() -> String;
    fn parse_attribute(text: &str) -> Option<Self>;
    /// The attribute's text, as the writer spells it.
    fn text(&self) -> String;
}

impl AttributeValue for f64 {
    fn expected() -> String {
        "a real number (xs:double)".into()
    }
    fn parse_attribute(text: &str) -> Option<Self> {
        match text.trim() {
            "INF" | "+INF" => Some(f64::INFINITY),
            "-INF" => Some(f64::NEG_INFINITY),
            "NaN" => Some(f64::NAN),
            // Rust also accepts "inf"/"nan" spellings, which xs:double does not: of the letters
            // only an exponent's may appear.
            t if t.contains(|c: char| c.is_ascii_alphabetic() && !"eE".contains(c)) => None,
            t => t.parse().ok(),
        }
    }
    fn text(&self) -> String {
        crate::emit::format_f64(*self)
    }
}

/// [`AttributeValue`] for types whose `Display` is the writer's spelling, each with what a
/// valid value looks like and how the reader parses the attribute's text.
macro_rules! display_attribute {
    ($($t:ty => $expected:expr, $parse:expr;)+) => {$(
        impl crate::attributes::AttributeValue for $t {
            fn expected() -> String {
                $expected.into()
            }
            fn parse_attribute(text: &str) -> Option<Self> {
                ($parse)(text)
            }
            fn text(&self) -> String {
                self.to_string()
            }
        }
    )+};
}
pub(crate) use display_attribute;

display_attribute!(
    String => "a string", |text: &str| Some(text.to_string());
    // xs:int and friends: one optional sign, then digits.
    u32 => "an unsigned 32-bit integer", |text: &str| text.trim().parse().ok();
    i32 => "a signed 32-bit integer", |text: &str| text.trim().parse().ok();
    i128 => "an integer", |text: &str| text.trim().parse().ok();
    bool => "a boolean (true, false, 1 or 0)", |text: &str| match text.trim() {
        "true" | "1" => Some(true),
        "false" | "0" => Some(false),
        _ => None,
    };
);

/// A space-separated list attribute (xs:list).
impl<T: AttributeValue> AttributeValue for Vec<T> {
    fn expected() -> String {
        format!("a space-separated list, each item {}", T::expected())
    }
    fn parse_attribute(text: &str) -> Option<Self> {
        text.split_whitespace()
            .map(|item| T::parse_attribute(item))
            .collect()
    }
    fn text(&self) -> String {
        let items: Vec<String> = self.iter().map(T::text).collect();
        items.join(" ")
    }
}

/// An element being read, with a human-readable description for error messages.
pub(crate) struct Element<'d> {
    pub(crate) node: Node<'d>,
    pub(crate) text: &'d str,
    pub(crate) label: String,
}

impl<'d> Element<'d> {
    /// The element `node` of the same document and reader, with its own label.
    pub(crate) fn labelled(&self, node: Node<'d>, label: String) -> Element<'d> {
        Element {
            node,
            text: self.text,
            label,
        }
    }

    /// A child element, labelled as `<name> in <parent label>`.
    pub(crate) fn sub(&self, node: Node<'d>) -> Element<'d> {
        self.labelled(node, format!("<{}> in {}", node.name(), self.label))
    }

    pub(crate) fn position(&self) -> Position {
        Position::of_offset(self.text, self.node.offset())
    }

    pub(crate) fn opt<T: AttributeValue>(&self, name: &'static str) -> Result<Option<T>, Error> {
        let parse =
            |raw| T::parse_attribute(raw).ok_or_else(|| self.invalid(name, raw, T::expected()));
        self.node.attr(name).map(parse).transpose()
    }

    /// The error for an attribute whose `value` is not `expected`.
    pub(crate) fn invalid(&self, attribute: &'static str, value: &str, expected: String) -> Error {
        Error::InvalidAttribute {
            element: self.label.clone(),
            attribute,
            value: value.to_string(),
            expected,
            position: self.position(),
        }
    }

    pub(crate) fn req<T: AttributeValue>(&self, name: &'static str) -> Result<T, Error> {
        self.opt(name)?.ok_or_else(|| Error::MissingAttribute {
            element: self.label.clone(),
            attribute: name,
            position: self.position(),
        })
    }

    pub(crate) fn or<T: AttributeValue>(&self, name: &'static str, default: T) -> Result<T, Error> {
        Ok(self.opt(name)?.unwrap_or(default))
    }

    pub(crate) fn child(&self, name: &'static str) -> Option<Node<'d>> {
        self.node.child(name)
    }

    /// The child element `name` read by its [`Attributes`], if there is one.
    pub(crate) fn read_child<T: Attributes>(&self, name: &'static str) -> Result<Option<T>, Error> {
        self.child(name)
            .map(|node| T::read(&self.sub(node)))
            .transpose()
    }

    /// The error for a required child element (described by `child`) that is missing.
    pub(crate) fn missing(&self, child: &'static str) -> Error {
        Error::MissingElement {
            element: self.label.clone(),
            child,
            position: self.position(),
        }
    }

    /// The required child element `name`, labelled as by [`Element::sub`].
    pub(crate) fn required(&self, name: &'static str) -> Result<Element<'d>, Error> {
        let node = self.child(name).ok_or_else(|| self.missing(name))?;
        Ok(self.sub(node))
    }
}
