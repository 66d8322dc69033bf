//! Bytes read as a modelDescription.xml (the reader, then the static checks and, for what reads,
//! the writer and a second read): nothing may panic, overflow the stack or run unbounded.
#![no_main]

use libfuzzer_sys::fuzz_target;
use model_description::ModelDescription;

fuzz_target!(|data: &[u8]| {
    let _ = model_description::xml::root_attribute(data, "fmiVersion");
    if let Ok(md) = ModelDescription::from_xml_bytes(data) {
        let _ = md.validate();
        let _ = ModelDescription::from_xml(&md.to_xml());
    }
});
