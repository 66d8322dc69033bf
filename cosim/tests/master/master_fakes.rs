//! The master's algorithm over in-process fake slaves whose closed loops have closed forms.
//!
//! Fakes: an integrator plant (input `u`, output `y`, y += h·u per step, no feedthrough,
//! parameter `y0`) and a sampled P controller (inputs `r`, `m`, output `u` = kp·(r − m)
//! computed at exit of initialization and at the end of each step from the inputs set before
//! it, parameter `kp`), mirroring the FMUs' interface.

use std::path::Path;

use cosim::importer::DescriptionView;
use cosim::model::ModelInfo;
use cosim::ssp::{parse_ssd, SystemStructure};
use cosim::{
    simulate, simulate_with, Algorithm, Assignment, Error, Input, InputTarget, RowSink, Signal,
    SimulationOptions, Slave, System, Value, VariableName,
};
use model_description::{
    Causality, Initial, ModelDescription, RealVariable, ScalarVariable, Variability, VariableValue,
};

fn real(name: &str, vr: u32, causality: Causality, start: Option<f64>) -> ScalarVariable {
    let mut v = ScalarVariable::new(
        name,
        vr,
        VariableValue::Real(RealVariable {
            start,
            ..Default::default()
        }),
    );
    v.causality = causality;
    match causality {
        Causality::Parameter => {
            v.variability = Variability::Fixed;
            v.initial = Some(Initial::Exact);
        }
        Causality::Output => v.initial = Some(Initial::Calculated),
        _ => {}
    }
    v
}

struct Fake {
    name: String,
    info: ModelInfo,
    values: Vec<f64>,
    kind: Kind,
    /// Fail (fmi2Error) at the first doStep at or after this time.
    fail_at: Option<f64>,
    calls: Vec<String>,
}

enum Kind {
    Integrator,
    Controller,
}

impl Fake {
    fn integrator(name: &str) -> Self {
        let mut md = ModelDescription::new("Integrator", "{0}");
        md.model_variables = vec![
            real("u", 0, Causality::Input, Some(0.0)),
            real("y", 1, Causality::Output, None),
            real("y0", 2, Causality::Parameter, Some(0.0)),
        ];
        Fake {
            name: name.into(),
            info: md.model_info::<cosim::fmi2::Fmi2>(),
            values: vec![0.0, 0.0, 0.0],
            kind: Kind::Integrator,
            fail_at: None,
            calls: Vec::new(),
        }
    }

    fn controller(name: &str) -> Self {
        let mut md = ModelDescription::new("P", "{1}");
        md.model_variables = vec![
            real("r", 0, Causality::Input, Some(0.0)),
            real("m", 1, Causality::Input, Some(0.0)),
            real("u", 2, Causality::Output, None),
            real("kp", 3, Causality::Parameter, Some(1.0)),
        ];
        Fake {
            name: name.into(),
            info: md.model_info::<cosim::fmi2::Fmi2>(),
            values: vec![0.0, 0.0, 0.0, 1.0],
            kind: Kind::Controller,
            fail_at: None,
            calls: Vec::new(),
        }
    }

    fn sample(&mut self) {
        if let Kind::Controller = self.kind {
            self.values[2] = self.values[3] * (self.values[0] - self.values[1]);
        }
    }
}

impl Slave for Fake {
    fn instance_name(&self) -> &str {
        &self.name
    }
    fn model(&self) -> &ModelInfo {
        &self.info
    }
    fn setup_experiment(&mut self, _start: f64, _stop: Option<f64>) -> cosim::Result<()> {
        self.calls.push("setup".into());
        Ok(())
    }
    fn enter_initialization_mode(&mut self) -> cosim::Result<()> {
        self.calls.push("enter".into());
        if let Kind::Integrator = self.kind {
            self.values[1] = self.values[2];
        }
        Ok(())
    }
    fn exit_initialization_mode(&mut self) -> cosim::Result<()> {
        self.calls.push("exit".into());
        self.sample();
        Ok(())
    }
    fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> cosim::Result<()> {
        for (&vr, &v) in vrs.iter().zip(values) {
            self.values[vr as usize] = v;
        }
        Ok(())
    }
    fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> cosim::Result<()> {
        for (&vr, v) in vrs.iter().zip(values) {
            *v = self.values[vr as usize];
        }
        Ok(())
    }
    fn set_integer(&mut self, _: &[u32], _: &[i32]) -> cosim::Result<()> {
        Ok(())
    }
    fn get_integer(&mut self, _: &[u32], _: &mut [i32]) -> cosim::Result<()> {
        Ok(())
    }
    fn set_boolean(&mut self, _: &[u32], _: &[bool]) -> cosim::Result<()> {
        Ok(())
    }
    fn get_boolean(&mut self, _: &[u32], _: &mut [bool]) -> cosim::Result<()> {
        Ok(())
    }
    fn do_step(&mut self, t: f64, h: f64) -> cosim::Result<()> {
        if self.fail_at.is_some_and(|f| t >= f) {
            return Err(Error::Status {
                component: self.name.clone(),
                function: "fmi2DoStep",
                status: "fmi2Error",
                time: t,
                last_log: vec!["boom".into()],
            });
        }
        match self.kind {
            Kind::Integrator => self.values[1] += h * self.values[0],
            Kind::Controller => self.sample(),
        }
        Ok(())
    }
    fn terminate(&mut self) -> cosim::Result<()> {
        self.calls.push("terminate".into());
        Ok(())
    }
    fn reset(&mut self) -> cosim::Result<()> {
        self.calls.push("reset".into());
        Ok(())
    }
}

fn var(component: &str, variable: &str) -> InputTarget {
    InputTarget::Variable(VariableName::new(component, variable))
}

fn ssd(plant_first: bool) -> String {
    let to_ctl = r#"<ssd:Connection startElement="plant" startConnector="y" endElement="ctl" endConnector="m"/>"#;
    let to_plant = r#"<ssd:Connection startElement="ctl" startConnector="u" endElement="plant" endConnector="u"/>"#;
    let (first, second) = if plant_first {
        (to_ctl, to_plant)
    } else {
        (to_plant, to_ctl)
    };
    format!(
        r#"<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription"
  xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="fake">
 <ssd:System name="fake">
  <ssd:Connectors><ssd:Connector name="ref" kind="input"/></ssd:Connectors>
  <ssd:Elements>
   <ssd:Component name="ctl" source="ctl.fmu">
    <ssd:ParameterBindings><ssd:ParameterBinding><ssd:ParameterValues>
     <ssv:ParameterSet version="1.0" name="p"><ssv:Parameters>
      <ssv:Parameter name="kp"><ssv:Real value="20"/></ssv:Parameter>
     </ssv:Parameters></ssv:ParameterSet>
    </ssd:ParameterValues></ssd:ParameterBinding></ssd:ParameterBindings>
   </ssd:Component>
   <ssd:Component name="plant" source="plant.fmu"/>
  </ssd:Elements>
  <ssd:Connections>{first}{second}
   <ssd:Connection startConnector="ref" endElement="ctl" endConnector="r"/>
  </ssd:Connections>
 </ssd:System>
 <ssd:DefaultExperiment startTime="0" stopTime="0.1"/>
</ssd:SystemStructureDescription>"#
    )
}

fn structure(plant_first: bool) -> SystemStructure {
    parse_ssd(&ssd(plant_first), Path::new("fake.ssd"), Path::new(".")).unwrap()
}

fn system_with(plant_first: bool, ctl: Fake, plant: Fake) -> System {
    System::new(
        Path::new("fake.ssd"),
        structure(plant_first),
        vec![Box::new(ctl), Box::new(plant)],
    )
    .unwrap()
}

fn system(plant_first: bool) -> System {
    system_with(
        plant_first,
        Fake::controller("ctl"),
        Fake::integrator("plant"),
    )
}

fn options(algorithm: Algorithm) -> SimulationOptions {
    SimulationOptions {
        step: Some(0.01),
        algorithm,
        parameters: vec![Assignment::real("ctl", "r", 2.0)],
        ..Default::default()
    }
}

const H: f64 = 0.01;
const KP: f64 = 20.0;

#[test]
fn gauss_seidel_plant_first_is_textbook_sampled_data_control() {
    let mut s = system(true);
    assert_eq!(s.step_order(), vec!["plant", "ctl"]);
    let r = simulate(&mut s, &options(Algorithm::GaussSeidel)).unwrap();
    assert_eq!(r.names, vec!["ctl.u", "plant.y"]);
    assert_eq!(r.steps, 10);
    assert_eq!(r.times.len(), 11);
    let y = r.column("plant.y").unwrap();
    // e_{k+1} = (1 − h kp) e_k, e_0 = r − y0 = 2.
    for (k, &yk) in y.iter().enumerate() {
        let exact = 2.0 - 2.0 * (1.0 - H * KP).powi(k as i32);
        assert!((yk - exact).abs() < 1e-12, "k = {k}: {yk} vs {exact}");
    }
    let u = r.column("ctl.u").unwrap();
    assert!(
        (u[0] - KP * 2.0).abs() < 1e-12,
        "u after initialization sampled at t0"
    );
    assert!((r.times[10] - 0.1).abs() < 1e-15);
}

/// Independent recurrence for the Jacobi coupling: the controller sees y one step late.
fn jacobi_reference(n: usize) -> Vec<f64> {
    let (r, mut y, mut u) = (2.0, 0.0, KP * 2.0);
    let mut out = vec![y];
    for _ in 0..n {
        let y_seen = y;
        y += H * u;
        u = KP * (r - y_seen);
        out.push(y);
    }
    out
}

#[test]
fn jacobi_delays_every_link_by_one_step() {
    let r = simulate(&mut system(true), &options(Algorithm::Jacobi)).unwrap();
    let y = r.column("plant.y").unwrap();
    let reference = jacobi_reference(10);
    for (k, (a, b)) in y.iter().zip(&reference).enumerate() {
        assert!((a - b).abs() < 1e-12, "k = {k}: {a} vs {b}");
    }
    // And it differs from Gauss–Seidel (the test can fail).
    let gs = simulate(&mut system(true), &options(Algorithm::GaussSeidel)).unwrap();
    assert!((gs.column("plant.y").unwrap()[3] - y[3]).abs() > 1e-3);
}

#[test]
fn gauss_seidel_order_follows_the_connection_list() {
    // Controller first: its sample at t_{k+1} sees y(t_k) and the plant then integrates that
    // fresh output over the step, so the recorded u is the plant-first u one row later.
    let mut s = system(false);
    assert_eq!(s.step_order(), vec!["ctl", "plant"]);
    let r = simulate(&mut s, &options(Algorithm::GaussSeidel)).unwrap();
    let (y, u) = (r.column("plant.y").unwrap(), r.column("ctl.u").unwrap());
    for k in 0..10 {
        let yk = 2.0 - 2.0 * (1.0 - H * KP).powi(k as i32);
        assert!((y[k] - yk).abs() < 1e-12, "k = {k}");
        assert!((u[k + 1] - KP * (2.0 - yk)).abs() < 1e-12, "k = {k}");
    }
    let plant_first = simulate(&mut system(true), &options(Algorithm::GaussSeidel)).unwrap();
    assert!((plant_first.column("ctl.u").unwrap()[1] - u[1]).abs() > 1.0);
}

#[test]
fn external_signal_on_a_system_port_is_sampled_at_the_start_of_each_step() {
    let mut opts = options(Algorithm::GaussSeidel);
    opts.parameters.clear();
    opts.inputs = vec![Input::new(
        InputTarget::Connector("ref".into()),
        Signal::parse("step:0.05:0:1", Path::new(".")).unwrap(),
    )];
    let r = simulate(&mut system(true), &opts).unwrap();
    let y = r.column("plant.y").unwrap();
    // Reference switches at t = 0.05 = step 5: the controller's sample at the end of step 5
    // (t = 0.06) is the first to see it; the plant moves from step 6 on.
    for (k, &yk) in y.iter().enumerate() {
        let exact = if k <= 6 {
            0.0
        } else {
            1.0 - (1.0 - H * KP).powi(k as i32 - 6)
        };
        assert!((yk - exact).abs() < 1e-12, "k = {k}: {yk} vs {exact}");
    }
}

#[test]
fn the_last_step_is_shortened_to_land_on_the_stop_time() {
    let mut opts = options(Algorithm::GaussSeidel);
    opts.stop = Some(0.025);
    let r = simulate(&mut system(true), &opts).unwrap();
    assert_eq!(r.times.len(), 4);
    assert_eq!(r.times[3], 0.025);
    let y = r.column("plant.y").unwrap();
    let y2 = 2.0 - 2.0 * (1.0 - H * KP).powi(2);
    let u2 = KP * (2.0 - y2);
    assert!((y[3] - (y2 + 0.005 * u2)).abs() < 1e-12);
}

#[test]
fn a_system_can_be_simulated_twice() {
    let mut s = system(true);
    let a = simulate(&mut s, &options(Algorithm::GaussSeidel)).unwrap();
    // The fakes keep state across reset (they do not implement it), but the master must
    // call setup/initialization again and re-set the parameters and start values.
    let b = simulate(&mut s, &options(Algorithm::GaussSeidel)).unwrap();
    assert_eq!(a.times, b.times);
}

struct Rows(Vec<(f64, Vec<f64>)>);

impl RowSink for Rows {
    fn header(&mut self, _: &[String]) -> cosim::Result<()> {
        Ok(())
    }
    fn row(&mut self, t: f64, v: &[f64]) -> cosim::Result<()> {
        self.0.push((t, v.to_vec()));
        Ok(())
    }
}

#[test]
fn a_failing_step_stops_the_run_with_the_component_and_log_and_keeps_earlier_rows() {
    let mut plant = Fake::integrator("plant");
    plant.fail_at = Some(0.045);
    let mut s = system_with(true, Fake::controller("ctl"), plant);
    let mut rows = Rows(Vec::new());
    let err = simulate_with(&mut s, &options(Algorithm::GaussSeidel), &mut rows).unwrap_err();
    let text = err.to_string();
    assert!(
        text.starts_with("plant: fmi2DoStep returned fmi2Error at t = 0.05"),
        "{text}"
    );
    assert!(text.contains("boom"), "{text}");
    // Rows at t = 0, 0.01, ..., 0.05 were produced before the failing step.
    assert_eq!(rows.0.len(), 6);
}

#[test]
fn bad_options_give_typed_one_line_errors() {
    let cases: Vec<(SimulationOptions, &str)> = vec![
        (
            SimulationOptions {
                step: Some(0.0),
                ..Default::default()
            },
            "invalid step size: 0 must be > 0",
        ),
        (
            SimulationOptions {
                step: Some(-1.0),
                ..Default::default()
            },
            "must be > 0",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                stop: Some(-1.0),
                ..Default::default()
            },
            "must be finite and after the start time 0",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                parameters: vec![Assignment::real("nope", "kp", 1.0)],
                ..Default::default()
            },
            "unknown component 'nope'",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                parameters: vec![Assignment::real("ctl", "nope", 1.0)],
                ..Default::default()
            },
            "ctl.nope: no such variable",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                parameters: vec![Assignment::new(
                    VariableName::new("ctl", "kp"),
                    Value::Boolean(true),
                )],
                ..Default::default()
            },
            "ctl.kp: parameter: value Boolean(true) does not fit a Real variable",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                parameters: vec![Assignment::real("plant", "y", 1.0)],
                ..Default::default()
            },
            "plant.y: cannot be set",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                inputs: vec![Input::new(var("ctl", "m"), Signal::Constant(1.0))],
                ..Default::default()
            },
            "ctl.m is already driven",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                inputs: vec![Input::new(var("plant", "y"), Signal::Constant(1.0))],
                ..Default::default()
            },
            "plant.y: is not an input",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                inputs: vec![Input::new(var("ctl", "r"), Signal::Constant(f64::NAN))],
                ..Default::default()
            },
            "signal 'ctl.r': value NaN at t = 0 is not finite",
        ),
        (
            SimulationOptions {
                step: Some(0.01),
                parameters: vec![Assignment::real("ctl", "kp", f64::NAN)],
                ..Default::default()
            },
            "ctl.kp: parameter: value NaN is not a finite number",
        ),
    ];
    for (opts, needle) in cases {
        let err = simulate(&mut system(true), &opts).unwrap_err().to_string();
        assert!(err.contains(needle), "expected '{needle}' in '{err}'");
        assert!(!err.contains('\n'), "one line: {err}");
    }
}

#[test]
fn inconsistent_wiring_is_rejected_when_the_system_is_assembled() {
    let text = ssd(true).replace(r#"endConnector="m""#, r#"endConnector="kp""#);
    let s = parse_ssd(&text, Path::new("w.ssd"), Path::new(".")).unwrap();
    let err = System::new(
        Path::new("w.ssd"),
        s,
        vec![
            Box::new(Fake::controller("ctl")),
            Box::new(Fake::integrator("plant")),
        ],
    )
    .unwrap_err()
    .to_string();
    assert!(err.contains("ctl.kp is not an input"), "{err}");
}
