//! `documentation/index.html` of the FMI 3.0 FMU: the variable table, the model's semantics
//! text, and how this FMU differs from its FMI 2.0 twin.

use std::fmt::Write;

use fmi_export::Model;
use model_description::escape_attribute as escape;

use crate::instance::{time_value_reference, type_name};

/// The documentation page of model `M`'s FMI 3.0 FMU.
pub fn documentation_html<M: Model>() -> String {
    let info = M::info();
    let id = M::MODEL_IDENTIFIER;
    let mut h = String::new();
    let _ = writeln!(
        h,
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>{id} (FMI 3.0)</title></head>\n<body>"
    );
    let _ = writeln!(h, "<h1>{id}</h1>\n<p>{}</p>", escape(info.description));
    let _ = writeln!(
        h,
        "<p>FMI 3.0 co-simulation FMU, instantiationToken <code>{}</code>.</p>",
        crate::description::instantiation_token::<M>()
    );
    let _ = writeln!(
        h,
        "<h2>FMI versions</h2>\n<p>This model ships as an FMI 2.0 and an FMI 3.0 co-simulation FMU, built from the same model code and the same variable declarations (<code>target/fmu/{id}.fmu</code> and <code>target/fmu/fmi3/{id}.fmu</code>). Both give bit-identical results for the same calls. The FMI 3.0 FMU differs only where the standard does: typed variables (Float64, Int32, Boolean instead of Real, Integer, Boolean), the instantiationToken instead of the GUID, an independent variable <code>time</code> (value reference {}), inputs with <code>initial=\"exact\"</code>, the ModelStructure by value reference, and no <code>fmi2SetupExperiment</code> (start and stop time come with <code>fmi3EnterInitializationMode</code>).</p>",
        time_value_reference::<M>()
    );
    // The models describe their steps with the FMI 2.0 names; the FMI 3.0 functions of the same
    // name (fmi3DoStep, fmi3ExitInitializationMode, fmi3Error) behave the same.
    let _ = writeln!(
        h,
        "<h2>Semantics</h2>\n{}",
        info.semantics_html.replace("fmi2", "fmi3")
    );
    fmi_export::docs::open_variable_table(&mut h, M::VARIABLES, type_name);
    let _ = writeln!(
        h,
        "<tr><td>time</td><td>{}</td><td>Float64</td><td>independent</td><td>continuous</td><td>–</td><td>s</td><td>Simulation time</td></tr>\n</table>",
        time_value_reference::<M>()
    );
    let _ = writeln!(
        h,
        "<h2>Conventions of the FMI 3.0 front end</h2>\n<ul>\n<li>Calls are checked against the co-simulation state machine of FMI 3.0; a call in the wrong state returns fmi3Error, is logged under <code>logStatusError</code> and, as the standard says, leaves the instance in Terminated (leave it with fmi3Reset or fmi3SetFMUState).</li>\n<li>No Event Mode (<code>hasEventMode=false</code>): instantiate with <code>eventModeUsed=false</code>; after fmi3ExitInitializationMode the FMU is in Step Mode. fmi3DoStep never requests event handling, termination or an early return, and sets <code>lastSuccessfulTime</code> to t + h.</li>\n<li>Unknown value references, NULL arrays, <code>nValues</code> different from the number of value references (all variables are scalars), non-finite Float64 values, a step size h ≤ 0 and a <code>currentCommunicationPoint</code> further than 1e-9·max(|t|, h) from the end of the previous step return fmi3Error.</li>\n<li>Typed get/set exist for Float64, Int32 and Boolean; the other types have no variables (a call with value references returns fmi3Error naming the variable's real type). Derivatives, clocks, configuration mode, per-element dependencies and the Model Exchange and Scheduled Execution functions return fmi3Error with a log line and leave the state unchanged.</li>\n</ul>\n</body>\n</html>"
    );
    h
}
