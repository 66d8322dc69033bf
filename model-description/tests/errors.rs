//! Bad input gives a typed error naming the problem and its position, never a panic.

use model_description::*;

const MINIMAL: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="2.0" modelName="M" guid="{g}">
  <CoSimulation modelIdentifier="M"/>
  <ModelVariables>
    <ScalarVariable name="y" valueReference="0" causality="output">
      <Real/>
    </ScalarVariable>
  </ModelVariables>
  <ModelStructure>
    <Outputs><Unknown index="1"/></Outputs>
  </ModelStructure>
</fmiModelDescription>
"#;

#[test]
fn the_minimal_document_reads() {
    let md = ModelDescription::from_xml(MINIMAL).unwrap();
    assert_eq!(md.model_variables[0].name, "y");
}

#[test]
fn mismatched_end_tag_is_an_xml_error_with_position() {
    let text = MINIMAL.replace("</ModelVariables>", "</ModelVariable>");
    match ModelDescription::from_xml(&text) {
        Err(Error::Xml { position, message }) => {
            // The bad end tag is on line 8 of the document.
            assert_eq!(position.line, 8, "{message}");
            assert!(message.contains("ModelVariable"), "{message}");
        }
        other => panic!("expected an XML error, got {other:?}"),
    }
}

#[test]
fn truncated_document_is_an_xml_error() {
    let text = &MINIMAL[..MINIMAL.find("</ModelStructure>").unwrap()];
    match ModelDescription::from_xml(text) {
        Err(Error::Xml { message, .. }) => assert!(message.contains("not closed"), "{message}"),
        other => panic!("expected an XML error, got {other:?}"),
    }
}

#[test]
fn empty_and_non_xml_text_are_xml_errors() {
    for text in ["", "   ", "hello", "<", "<a", "<?xml version=\"1.0\"?>"] {
        assert!(
            matches!(ModelDescription::from_xml(text), Err(Error::Xml { .. })),
            "{text:?} gave {:?}",
            ModelDescription::from_xml(text)
        );
    }
}

#[test]
fn bad_attribute_syntax_is_an_xml_error() {
    let text = MINIMAL.replace("modelName=\"M\"", "modelName=M");
    assert!(matches!(
        ModelDescription::from_xml(&text),
        Err(Error::Xml {
            position: Position { line: 2, .. },
            ..
        })
    ));
}

#[test]
fn wrong_root_is_reported() {
    let err = ModelDescription::from_xml("<fmiModelDescriptions fmiVersion='2.0'/>").unwrap_err();
    assert!(matches!(&err, Error::WrongRoot { found, .. } if found == "fmiModelDescriptions"));
    assert!(err.to_string().contains("fmiModelDescriptions"));
}

#[test]
fn missing_required_root_attribute() {
    let text = MINIMAL.replace(" guid=\"{g}\"", "");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    assert_eq!(
        err,
        Error::MissingAttribute {
            element: "<fmiModelDescription>".into(),
            attribute: "guid",
            position: Position { line: 2, column: 1 },
        }
    );
    assert!(err.to_string().contains("\"guid\""), "{err}");
}

#[test]
fn missing_value_reference_names_the_variable() {
    let text = MINIMAL.replace(" valueReference=\"0\"", "");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    match &err {
        Error::MissingAttribute {
            element,
            attribute,
            position,
        } => {
            assert_eq!(*attribute, "valueReference");
            assert!(element.contains("\"y\""), "{element}");
            assert_eq!((position.line, position.column), (5, 5));
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn missing_name_gives_the_variable_number() {
    let text = MINIMAL.replace(" name=\"y\"", "");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    assert!(
        matches!(&err, Error::MissingAttribute { attribute: "name", element, .. } if element.contains("number 1")),
        "{err:?}"
    );
}

#[test]
fn missing_model_identifier() {
    let text = MINIMAL.replace(" modelIdentifier=\"M\"", "");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    assert!(matches!(
        &err,
        Error::MissingAttribute { attribute: "modelIdentifier", element, .. } if element.starts_with("<CoSimulation>")
    ));
}

#[test]
fn missing_type_element_and_missing_sections() {
    let text = MINIMAL.replace("<Real/>", "<Annotations/>");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    assert!(
        matches!(&err, Error::MissingElement { element, .. } if element.contains("\"y\"")),
        "{err:?}"
    );

    let text = MINIMAL
        .replace("<ModelStructure>", "<ModelStructures>")
        .replace("</ModelStructure>", "</ModelStructures>");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    assert!(
        matches!(
            err,
            Error::MissingElement {
                child: "ModelStructure",
                ..
            }
        ),
        "{err:?}"
    );

    let text = MINIMAL.replace("ModelVariables>", "Variables>");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    assert!(
        matches!(
            err,
            Error::MissingElement {
                child: "ModelVariables",
                ..
            }
        ),
        "{err:?}"
    );
}

#[test]
fn bad_enum_value_lists_the_allowed_ones() {
    let text = MINIMAL.replace("causality=\"output\"", "causality=\"outptu\"");
    let err = ModelDescription::from_xml(&text).unwrap_err();
    match &err {
        Error::InvalidAttribute {
            element,
            attribute,
            value,
            expected,
            position,
        } => {
            assert_eq!((*attribute, value.as_str()), ("causality", "outptu"));
            assert!(element.contains("\"y\""));
            assert!(expected.contains("calculatedParameter") && expected.contains("independent"));
            assert_eq!(position.line, 5);
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn bad_numbers_and_booleans() {
    let cases = [
        ("<Real/>", "<Real start=\"1,5\"/>", "start"),
        ("<Real/>", "<Real start=\"inf\"/>", "start"),
        ("<Real/>", "<Real derivative=\"-1\"/>", "derivative"),
        (
            "valueReference=\"0\"",
            "valueReference=\"4294967296\"",
            "valueReference",
        ),
        (
            "<CoSimulation ",
            "<CoSimulation canInterpolateInputs=\"yes\" ",
            "canInterpolateInputs",
        ),
        (
            "<Unknown index=\"1\"/>",
            "<Unknown index=\"1\" dependencies=\"1 x\"/>",
            "dependencies",
        ),
        (
            "<Unknown index=\"1\"/>",
            "<Unknown index=\"1\" dependencies=\"\" dependenciesKind=\"linear\"/>",
            "dependenciesKind",
        ),
    ];
    for (from, to, attribute_name) in cases {
        let text = MINIMAL.replace(from, to);
        assert_ne!(text, MINIMAL);
        match ModelDescription::from_xml(&text) {
            Err(Error::InvalidAttribute { attribute, .. }) => {
                assert_eq!(attribute, attribute_name, "{to}")
            }
            other => panic!("{to}: {other:?}"),
        }
    }
}

#[test]
fn invalid_utf8_bytes_are_an_encoding_error() {
    let mut bytes = MINIMAL.as_bytes().to_vec();
    bytes[60] = 0xFF;
    assert!(matches!(
        ModelDescription::from_xml_bytes(&bytes),
        Err(Error::Encoding { .. })
    ));
}

#[test]
fn positions_count_characters_not_bytes() {
    let text = "ab\nλμ<x";
    assert_eq!(
        Position::of_offset(text, text.find('<').unwrap()),
        Position { line: 2, column: 3 }
    );
}

mod random {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig { cases: 512, ..ProptestConfig::default() })]

        /// Random bytes: an error (or, improbably, a description), never a panic.
        #[test]
        fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..400)) {
            let _ = ModelDescription::from_xml_bytes(&bytes);
        }

        /// A valid document cut at any point, or with one byte replaced: never a panic, and
        /// a truncated document is always rejected.
        #[test]
        fn damaged_documents_never_panic(cut in 0..MINIMAL.len(), at in 0..MINIMAL.len(), byte in any::<u8>()) {
            if MINIMAL.is_char_boundary(cut) && cut < MINIMAL.trim_end().len() {
                prop_assert!(ModelDescription::from_xml(&MINIMAL[..cut]).is_err());
            }
            let mut bytes = MINIMAL.as_bytes().to_vec();
            bytes[at] = byte;
            if let Ok(md) = ModelDescription::from_xml_bytes(&bytes) {
                // Whatever was read must be writable and read back the same.
                prop_assert_eq!(ModelDescription::from_xml(&md.to_xml()), Ok(md.clone()));
                let _ = md.validate();
            }
        }
    }
}
