//! Building blocks of both writers (FMI 2.0 and 3.0): attribute lists, indented XML text, and
//! the text forms of numbers and attribute values.

use crate::attributes::AttributeValue;
use crate::common::Attributes;

/// Formats an f64 as an `xs:double` that parses back to the same bits: Rust's shortest
/// round-trip digits, in exponent form for very large or very small magnitudes, and
/// `INF`/`-INF`/`NaN` for the non-finite values.
pub fn format_f64(x: f64) -> String {
    if x.is_nan() {
        "NaN".to_string()
    } else if x.is_infinite() {
        if x > 0.0 { "INF" } else { "-INF" }.to_string()
    } else if x != 0.0 && (x.abs() >= 1e16 || x.abs() < 1e-5) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

/// Escapes text for a double-quoted attribute value; tab, newline and carriage return become
/// character references so that attribute-value normalisation keeps them.
pub fn escape_attribute(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c => out.push(c),
        }
    }
    out
}

/// Attributes of one element, in the order they will be written.
#[derive(Default)]
pub(crate) struct Attrs(Vec<(&'static str, String)>);

impl Attrs {
    pub(crate) fn attr<T: AttributeValue>(mut self, name: &'static str, value: &T) -> Self {
        self.0.push((name, value.text()));
        self
    }
    pub(crate) fn opt<T: AttributeValue>(self, name: &'static str, value: &Option<T>) -> Self {
        value.iter().fold(self, |attrs, v| attrs.attr(name, v))
    }
    /// An attribute written only when its text differs from the schema default's: `-0.0`
    /// differs from a default of `0.0` and is written, so it reads back bit-exact.
    pub(crate) fn unless<T: AttributeValue>(
        self,
        name: &'static str,
        value: &T,
        default: &T,
    ) -> Self {
        if value.text() == default.text() {
            self
        } else {
            self.attr(name, value)
        }
    }
    /// The type element's attributes after the variable's, as FMI 3.0 orders them: the
    /// variable's `initial` moves after the type's `declaredType` (if any), before the rest.
    pub(crate) fn then_type(mut self, mut element: Attrs) -> Self {
        let initial = self.0.iter().position(|(name, _)| *name == "initial");
        let initial = initial.map(|i| self.0.remove(i));
        let declared = element
            .0
            .first()
            .is_some_and(|(name, _)| *name == "declaredType");
        let rest = element.0.split_off(usize::from(declared));
        self.0
            .extend(element.0.into_iter().chain(initial).chain(rest));
        self
    }
}

/// Builds indented XML text: two spaces per level, one element per line.
pub(crate) struct Out {
    text: String,
    depth: usize,
}

impl Out {
    /// An empty document: just the XML declaration.
    pub(crate) fn document() -> Self {
        Out {
            text: String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"),
            depth: 0,
        }
    }

    /// The text written so far.
    pub(crate) fn into_text(self) -> String {
        self.text
    }

    /// An element without children: `<name .../>`.
    pub(crate) fn empty(&mut self, name: &str, attrs: Attrs) {
        self.parent(name, attrs, |_| {});
    }

    /// An empty element with the attributes of `element`, if there is one.
    pub(crate) fn element<T: Attributes>(&mut self, name: &str, element: Option<&T>) {
        if let Some(element) = element {
            self.empty(name, element.write(Attrs::default()));
        }
    }

    pub(crate) fn open(&mut self, name: &str, attrs: Attrs) {
        self.text += &format!("{}<{name}", "  ".repeat(self.depth));
        for (key, value) in attrs.0 {
            self.text += &format!(" {key}=\"{}\"", escape_attribute(&value));
        }
        self.text.push_str(">\n");
        self.depth += 1;
    }

    /// An element with the children `children` writes, or an empty element when it writes
    /// none, so that callers need not test for them beforehand.
    pub(crate) fn parent(&mut self, name: &str, attrs: Attrs, children: impl FnOnce(&mut Out)) {
        self.open(name, attrs);
        let open_end = self.text.len();
        children(self);
        if self.text.len() == open_end {
            self.text.truncate(open_end - ">\n".len());
            self.text.push_str("/>\n");
            self.depth -= 1;
        } else {
            self.close(name);
        }
    }

    pub(crate) fn close(&mut self, name: &str) {
        self.depth -= 1;
        self.text += &format!("{}</{name}>\n", "  ".repeat(self.depth));
    }
}
