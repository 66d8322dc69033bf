//! `documentation/index.html`: a short page generated from the variable table and the model's
//! own semantics text.

use std::fmt::Write;

use fmi_export::Model;
use model_description::escape_attribute as escape;

/// The documentation page of model `M`.
pub fn documentation_html<M: Model>() -> String {
    let info = M::info();
    let id = M::MODEL_IDENTIFIER;
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>{id}</title></head>\n<body>"
    );
    let _ = writeln!(h, "<h1>{id}</h1>\n<p>{}</p>", escape(info.description));
    let _ = writeln!(
        h,
        "<p>FMI 2.0 co-simulation FMU, GUID <code>{}</code>. The same model also ships as an FMI 3.0 co-simulation FMU (<code>target/fmu/fmi3/{id}.fmu</code>, same code, same variables plus the independent <code>time</code>, bit-identical results); its documentation page lists the differences the standard requires.</p>",
        crate::description::guid::<M>()
    );
    let _ = writeln!(h, "<h2>Semantics</h2>\n{}", info.semantics_html);
    fmi_export::docs::open_variable_table(&mut h, M::VARIABLES, fmi_export::VarType::name);
    let _ = writeln!(h, "</table>");
    let _ = writeln!(
        h,
        "<h2>Conventions of the FMI layer</h2>\n<ul>\n<li>Calls are checked against the state machine of FMI 2.0.4 section 4.2.4; a call in the wrong state returns fmi2Error, is logged under <code>logStatusError</code> and puts the instance into the error state (leave it with fmi2Reset or fmi2SetFMUstate).</li>\n<li>Unknown value references, NULL arrays, non-finite Real values, a step size h ≤ 0 and a <code>currentCommunicationPoint</code> further than 1e-9·max(|t|, h) from the end of the previous step return fmi2Error.</li>\n<li>fmi2GetStatus, fmi2GetIntegerStatus and fmi2GetStringStatus return fmi2Discard (doStep is synchronous); fmi2GetRealStatus(fmi2LastSuccessfulTime) and fmi2GetBooleanStatus(fmi2Terminated) are answered.</li>\n<li>Directional and input/output derivatives are not provided, and no step is ever pending: fmi2GetDirectionalDerivative, fmi2SetRealInputDerivatives, fmi2GetRealOutputDerivatives and fmi2CancelStep return fmi2Discard with the reason (category <code>logStatusWarning</code>), write nothing and leave the instance as it was.</li>\n<li>A panic inside the FMU is caught: the call returns fmi2Error with the panic's message and location in the log, and nothing is printed on the host's stderr.</li>\n</ul>\n</body>\n</html>"
    );
    h
}
