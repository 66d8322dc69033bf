//! Hostile documents give a typed error instead of exhausting the stack or memory.

use model_description::{Error, ModelDescription};

#[test]
fn deeply_nested_xml_is_an_error_not_a_stack_overflow() {
    // About 1 MB and 150,000 levels, inside an otherwise plausible description.
    let text = format!(
        r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">{}{}</fmiModelDescription>"#,
        "<a>".repeat(150_000),
        "</a>".repeat(150_000)
    );
    match ModelDescription::from_xml(&text) {
        Err(Error::Xml { message, position }) => {
            assert!(message.contains("deeper than the limit of 256"), "{message}");
            assert_eq!(position.line, 1);
        }
        other => panic!("expected an XML error, got {other:?}"),
    }
}

#[test]
fn an_oversized_description_is_an_error() {
    let text = format!(
        r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g"><!--{}--></fmiModelDescription>"#,
        " ".repeat(model_description::xml::DEFAULT_LIMITS.max_bytes)
    );
    let err = ModelDescription::from_xml(&text).unwrap_err().to_string();
    assert!(err.contains("more than the limit"), "{err}");
}
