//! `documentation/index.html` of either version's FMU: one page generator, with the version's
//! names and its own conventions from [`Describe`].

use model_description::escape_attribute as escape;

use crate::description::{time_variable, token, Describe};
use crate::{Model, VarType};

/// The documentation page of model `M`'s FMU of version `V`.
pub fn documentation_html<M: Model, V: Describe>() -> String {
    let info = M::info();
    let (id, p, version) = (M::MODEL_IDENTIFIER, V::PREFIX, V::VERSION);
    let rows: String = (M::VARIABLES.iter().chain(&time_variable::<M, V>()))
        .map(|v| {
            let start = v.start_value().map_or("–".into(), |x| x.to_string());
            format!(
                "<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{start}</td><td>{}</td><td>{}</td></tr>\n",
                escape(v.name),
                v.value_reference,
                V::type_name(v.var_type),
                v.causality,
                v.variability,
                escape(v.unit.unwrap_or("–")),
                escape(v.description)
            )
        })
        .collect();
    format!(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head><meta charset=\"utf-8\"><title>{id} (FMI {version})</title></head>\n<body>\n\
         <h1>{id}</h1>\n<p>{description}</p>\n\
         <p>FMI {version} co-simulation FMU, {token_name} <code>{token}</code>.</p>\n\
         <h2>FMI versions</h2>\n<p>The same model code and variable declarations give an FMI 2.0 and an FMI 3.0 co-simulation FMU, through one export layer; both give bit-identical results for the same calls. The FMI 3.0 FMU differs only where the standard does: typed variables (Float64, Int32, Boolean instead of Real, Integer, Boolean), the instantiationToken instead of the GUID, an independent variable <code>time</code> (value reference {time}), inputs with <code>initial=\"exact\"</code>, the ModelStructure by value reference, and no <code>fmi2SetupExperiment</code> (start and stop time come with <code>fmi3EnterInitializationMode</code>).</p>\n\
         <h2>Semantics</h2>\n<p>Functions and statuses are named without their version prefix: DoStep is {p}DoStep here, Discard is {p}Discard.</p>\n{semantics}\n\
         <h2>Variables</h2>\n<table border=\"1\">\n<tr><th>name</th><th>value reference</th><th>type</th><th>causality</th><th>variability</th><th>start</th><th>unit</th><th>description</th></tr>\n\
         {rows}</table>\n\
         <h2>Conventions of the FMI layer</h2>\n<ul>\n{conventions}\n<li>Unknown value references, NULL arrays, non-finite {real} values, a step size h ≤ 0 and a <code>currentCommunicationPoint</code> further than 1e-9·max(|t|, h) from the end of the previous step return {p}Error.</li>\n<li>Functions of capabilities this FMU does not have (directional and output derivatives, input interpolation, asynchronous steps, and in FMI 3.0 the Model Exchange and Scheduled Execution interfaces, Event Mode, clocks, configuration) return {p}Discard with the reason (category <code>logStatusWarning</code>), write nothing and leave the instance as it was.</li>\n<li>A saved FMU state is checked when it is deserialized (format, checksum, {token_name}, every value as a set would check it, the model's own consistency checks); a state that cannot be written so that it reads back is refused with {p}Error.</li>\n<li>A panic inside the FMU is caught: the call returns {p}Error with the panic's message and location in the log, and nothing is printed on the host's stderr.</li>\n<li>A callback (the logger) calling back into the instance it was called from gets {p}Error and changes nothing; {free} from a callback frees the instance when the call that logged returns.</li>\n</ul>\n</body>\n</html>\n",
        description = escape(info.description),
        token_name = V::TOKEN_NAME,
        token = token::<M, V>(),
        time = M::VARIABLES.len(),
        semantics = info.semantics_html,
        conventions = V::CONVENTIONS_HTML,
        real = V::type_name(VarType::Real),
        free = V::c_name(V::FREE_INSTANCE),
    )
}
