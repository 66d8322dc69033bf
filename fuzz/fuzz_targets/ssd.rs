//! Bytes read as an SSD (SystemStructure.ssd): nothing may panic, overflow the stack or run
//! unbounded. References resolve against a folder that does not exist, so no file is read.
#![no_main]

use std::path::Path;

use libfuzzer_sys::fuzz_target;

fuzz_target!(|data: &[u8]| {
    if let Ok(text) = std::str::from_utf8(data) {
        let base = Path::new("/nonexistent-fuzz-base");
        if let Ok(s) = cosim::ssp::parse_ssd(text, Path::new("fuzz.ssd"), base) {
            let _ = s.output_sources();
            for c in &s.system_connectors {
                let _ = s.input_targets(&c.name);
            }
        }
    }
});
