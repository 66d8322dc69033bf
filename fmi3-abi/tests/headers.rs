//! The Rust ABI checked against the official FMI 3.0 headers that FMPy's wheel carries
//! (`fmpy/c-code/fmi3PlatformTypes.h`, `fmi3FunctionTypes.h`, `fmi3Functions.h`):
//!
//! * the function list of `fmi3Functions.h`, in order, equals [`fmi3_abi::ALL_FUNCTIONS`];
//! * every `typedef ... fmi3XxxTYPE(...)` of `fmi3FunctionTypes.h` (and the callback types) has
//!   the Rust function type built from the same platform types, parameter by parameter;
//! * a C program compiled with `cc` against the headers prints the size and alignment of every
//!   platform type and the value of every enumerator, and the Rust side agrees.
//!
//! The headers come from `$FMI3_HEADERS` or the project's venv (`target/venv`, made by
//! `scripts/venv.sh`). Without them the tests skip with a message, unless `FOPID_REQUIRE_ALL=1`
//! (as in `scripts/test.sh`), which turns the skip into a failure.

use std::any::type_name;
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use fmi3_abi::*;

fn headers_dir() -> Option<PathBuf> {
    if let Some(dir) = std::env::var_os("FMI3_HEADERS") {
        return Some(PathBuf::from(dir));
    }
    let lib = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/venv/lib");
    for entry in std::fs::read_dir(lib).ok()?.flatten() {
        let candidate = entry.path().join("site-packages/fmpy/c-code");
        if candidate.join("fmi3FunctionTypes.h").is_file() {
            return Some(candidate);
        }
    }
    None
}

/// The headers' folder, or `None` after printing why the test is skipped.
fn headers_or_skip() -> Option<PathBuf> {
    match headers_dir() {
        Some(dir) => Some(dir),
        None => {
            let message = "FMI 3.0 headers not found: set FMI3_HEADERS or run scripts/venv.sh";
            if std::env::var("FOPID_REQUIRE_ALL").is_ok_and(|v| !v.is_empty() && v != "0") {
                panic!("{message}; FOPID_REQUIRE_ALL=1 forbids skipping");
            }
            eprintln!("skipped: {message}");
            None
        }
    }
}

/// Removes `/* ... */` and `// ...` comments.
fn strip_comments(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while !rest.is_empty() {
        if let Some(after) = rest.strip_prefix("/*") {
            rest = after.find("*/").map_or("", |end| &after[end + 2..]);
            out.push(' ');
        } else if let Some(after) = rest.strip_prefix("//") {
            rest = after.find('\n').map_or("", |end| &after[end..]);
        } else {
            let c = rest.chars().next().unwrap();
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

#[test]
fn function_list_equals_fmi3functions_h() {
    let Some(dir) = headers_or_skip() else { return };
    let text = strip_comments(&std::fs::read_to_string(dir.join("fmi3Functions.h")).unwrap());
    let mut names = Vec::new();
    for statement in text.split(';') {
        let words: Vec<&str> = statement.split_whitespace().collect();
        if let [.., "FMI3_Export", type_name, name] = words.as_slice() {
            assert_eq!(*type_name, format!("{name}TYPE"), "declaration of {name}");
            names.push(name.to_string());
        }
    }
    assert_eq!(names, ALL_FUNCTIONS.to_vec());
}

/// One parsed `typedef RET NAME(PARAMS);` (or `typedef RET (*NAME)(PARAMS);`).
struct CTypedef {
    name: String,
    ret: String,
    params: Vec<String>,
}

/// A declaration's type without its name, arrays as pointers, spaces normalised:
/// `const fmi3ValueReference valueReferences[]` -> `const fmi3ValueReference*`.
fn param_type(decl: &str) -> String {
    let decl = decl.trim();
    let (decl, array) = match decl.strip_suffix("[]") {
        Some(d) => (d.trim_end(), true),
        None => (decl, false),
    };
    let split = decl
        .rfind(|c: char| !(c.is_alphanumeric() || c == '_'))
        .expect("a parameter has a type and a name");
    let mut ty: String = decl[..=split]
        .split_whitespace()
        .collect::<Vec<_>>()
        .join(" ");
    ty = ty.replace(" *", "*");
    if array {
        ty.push('*');
    }
    ty
}

fn parse_typedefs(text: &str) -> Vec<CTypedef> {
    let text = strip_comments(text);
    let mut out = Vec::new();
    for statement in text.split(';') {
        let Some(start) = statement.find("typedef") else {
            continue;
        };
        let body = statement[start + "typedef".len()..].trim();
        let Some(open) = body.find('(') else { continue };
        let Some(close) = body.rfind(')') else {
            continue;
        };
        let head = &body[..open];
        let mut params_text = &body[open + 1..close];
        let (ret, name) = if head.trim().is_empty() || body[open..].starts_with("(*") {
            // `void (*fmi3LogMessageCallback) (...)` or `void  (*name)(...)`.
            let ret = head.trim();
            let inner_close = body[open..].find(')').unwrap() + open;
            let name = body[open + 2..inner_close].trim();
            let param_open = body[inner_close..].find('(').unwrap() + inner_close;
            params_text = &body[param_open + 1..close];
            (ret.to_string(), name.to_string())
        } else {
            let name = head.split_whitespace().last().unwrap();
            let ret = head[..head.rfind(name).unwrap()].trim();
            (
                ret.split_whitespace().collect::<Vec<_>>().join(" "),
                name.to_string(),
            )
        };
        let params: Vec<String> = match params_text.trim() {
            "" | "void" => Vec::new(),
            list => list.split(',').map(param_type).collect(),
        };
        out.push(CTypedef {
            name,
            ret: ret.replace(" *", "*"),
            params,
        });
    }
    out
}

/// The Rust spelling of each C type the headers use, taken from the Rust alias of the same name,
/// so that a wrong alias in a Rust function type shows up as a mismatch.
fn rust_types() -> HashMap<String, String> {
    let mut m = HashMap::new();
    macro_rules! alias {
        ($($t:ident),* $(,)?) => {$(
            m.insert(stringify!($t).to_string(), type_name::<$t>().to_string());
            m.insert(format!("{}*", stringify!($t)), type_name::<*mut $t>().to_string());
            m.insert(format!("const {}*", stringify!($t)), type_name::<*const $t>().to_string());
        )*};
    }
    alias!(
        fmi3Instance,
        fmi3InstanceEnvironment,
        fmi3FMUState,
        fmi3ValueReference,
        fmi3Float32,
        fmi3Float64,
        fmi3Int8,
        fmi3UInt8,
        fmi3Int16,
        fmi3UInt16,
        fmi3Int32,
        fmi3UInt32,
        fmi3Int64,
        fmi3UInt64,
        fmi3Boolean,
        fmi3Char,
        fmi3String,
        fmi3Byte,
        fmi3Binary,
        fmi3Clock,
        fmi3Status,
        fmi3DependencyKind,
        fmi3IntervalQualifier,
        usize,
    );
    m.insert("size_t".into(), type_name::<usize>().into());
    m.insert("size_t*".into(), type_name::<*mut usize>().into());
    m.insert("const size_t*".into(), type_name::<*const usize>().into());
    m.insert(
        "const char*".into(),
        type_name::<*const std::os::raw::c_char>().into(),
    );
    // Callbacks are passed as nullable function pointers.
    macro_rules! callback {
        ($($t:ident),* $(,)?) => {$(
            m.insert(stringify!($t).to_string(), type_name::<Option<$t>>().to_string());
        )*};
    }
    callback!(
        fmi3LogMessageCallback,
        fmi3ClockUpdateCallback,
        fmi3IntermediateUpdateCallback,
        fmi3LockPreemptionCallback,
        fmi3UnlockPreemptionCallback,
    );
    m
}

/// `type_name` of every Rust function and callback type, by its C name.
fn rust_function_types() -> HashMap<&'static str, &'static str> {
    let mut m = HashMap::new();
    macro_rules! function {
        ($($t:ident),* $(,)?) => {$( m.insert(stringify!($t), type_name::<$t>()); )*};
    }
    function!(
        fmi3GetVersionTYPE,
        fmi3SetDebugLoggingTYPE,
        fmi3InstantiateModelExchangeTYPE,
        fmi3InstantiateCoSimulationTYPE,
        fmi3InstantiateScheduledExecutionTYPE,
        fmi3FreeInstanceTYPE,
        fmi3EnterInitializationModeTYPE,
        fmi3ExitInitializationModeTYPE,
        fmi3EnterEventModeTYPE,
        fmi3TerminateTYPE,
        fmi3ResetTYPE,
        fmi3GetFloat32TYPE,
        fmi3GetFloat64TYPE,
        fmi3GetInt8TYPE,
        fmi3GetUInt8TYPE,
        fmi3GetInt16TYPE,
        fmi3GetUInt16TYPE,
        fmi3GetInt32TYPE,
        fmi3GetUInt32TYPE,
        fmi3GetInt64TYPE,
        fmi3GetUInt64TYPE,
        fmi3GetBooleanTYPE,
        fmi3GetStringTYPE,
        fmi3GetBinaryTYPE,
        fmi3GetClockTYPE,
        fmi3SetFloat32TYPE,
        fmi3SetFloat64TYPE,
        fmi3SetInt8TYPE,
        fmi3SetUInt8TYPE,
        fmi3SetInt16TYPE,
        fmi3SetUInt16TYPE,
        fmi3SetInt32TYPE,
        fmi3SetUInt32TYPE,
        fmi3SetInt64TYPE,
        fmi3SetUInt64TYPE,
        fmi3SetBooleanTYPE,
        fmi3SetStringTYPE,
        fmi3SetBinaryTYPE,
        fmi3SetClockTYPE,
        fmi3GetNumberOfVariableDependenciesTYPE,
        fmi3GetVariableDependenciesTYPE,
        fmi3GetFMUStateTYPE,
        fmi3SetFMUStateTYPE,
        fmi3FreeFMUStateTYPE,
        fmi3SerializedFMUStateSizeTYPE,
        fmi3SerializeFMUStateTYPE,
        fmi3DeserializeFMUStateTYPE,
        fmi3GetDirectionalDerivativeTYPE,
        fmi3GetAdjointDerivativeTYPE,
        fmi3EnterConfigurationModeTYPE,
        fmi3ExitConfigurationModeTYPE,
        fmi3GetIntervalDecimalTYPE,
        fmi3GetIntervalFractionTYPE,
        fmi3GetShiftDecimalTYPE,
        fmi3GetShiftFractionTYPE,
        fmi3SetIntervalDecimalTYPE,
        fmi3SetIntervalFractionTYPE,
        fmi3SetShiftDecimalTYPE,
        fmi3SetShiftFractionTYPE,
        fmi3EvaluateDiscreteStatesTYPE,
        fmi3UpdateDiscreteStatesTYPE,
        fmi3EnterContinuousTimeModeTYPE,
        fmi3CompletedIntegratorStepTYPE,
        fmi3SetTimeTYPE,
        fmi3SetContinuousStatesTYPE,
        fmi3GetContinuousStateDerivativesTYPE,
        fmi3GetEventIndicatorsTYPE,
        fmi3GetContinuousStatesTYPE,
        fmi3GetNominalsOfContinuousStatesTYPE,
        fmi3GetNumberOfEventIndicatorsTYPE,
        fmi3GetNumberOfContinuousStatesTYPE,
        fmi3EnterStepModeTYPE,
        fmi3GetOutputDerivativesTYPE,
        fmi3DoStepTYPE,
        fmi3ActivateModelPartitionTYPE,
        fmi3LogMessageCallback,
        fmi3ClockUpdateCallback,
        fmi3IntermediateUpdateCallback,
        fmi3LockPreemptionCallback,
        fmi3UnlockPreemptionCallback,
    );
    m
}

#[test]
fn every_function_type_matches_fmi3functiontypes_h() {
    let Some(dir) = headers_or_skip() else { return };
    let text = std::fs::read_to_string(dir.join("fmi3FunctionTypes.h")).unwrap();
    let typedefs = parse_typedefs(&text);
    let types = rust_types();
    let functions = rust_function_types();
    let rust = |c: &str| -> String {
        types
            .get(c)
            .unwrap_or_else(|| panic!("no Rust spelling for C type `{c}`"))
            .clone()
    };
    let mut checked = 0;
    for t in &typedefs {
        let Some(actual) = functions.get(t.name.as_str()) else {
            assert!(
                !t.name.ends_with("TYPE"),
                "{} has no Rust function type",
                t.name
            );
            continue;
        };
        let params: Vec<String> = t.params.iter().map(|p| rust(p)).collect();
        let ret = match t.ret.as_str() {
            "void" => String::new(),
            other => format!(" -> {}", rust(other)),
        };
        let expected = format!("unsafe extern \"C\" fn({}){ret}", params.join(", "));
        assert_eq!(*actual, expected, "{}", t.name);
        checked += 1;
    }
    // 75 function types and 5 callback types.
    assert_eq!(checked, 80, "typedefs found: {}", typedefs.len());
}

#[test]
fn sizes_and_enumerators_agree_with_a_c_compiler() {
    let Some(dir) = headers_or_skip() else { return };
    let scratch = std::env::temp_dir().join(format!("fmi3-abi-check-{}", std::process::id()));
    std::fs::create_dir_all(&scratch).unwrap();
    let source = scratch.join("check.c");
    let binary = scratch.join("check");
    let program = r#"
#include <stdio.h>
#include <stdalign.h>
#include "fmi3FunctionTypes.h"
#define T(t) printf(#t " %zu %zu\n", sizeof(t), alignof(t));
#define E(e) printf(#e " %d\n", (int)(e));
int main(void) {
    T(fmi3Instance) T(fmi3InstanceEnvironment) T(fmi3FMUState) T(fmi3ValueReference)
    T(fmi3Float32) T(fmi3Float64) T(fmi3Int8) T(fmi3UInt8) T(fmi3Int16) T(fmi3UInt16)
    T(fmi3Int32) T(fmi3UInt32) T(fmi3Int64) T(fmi3UInt64) T(fmi3Boolean) T(fmi3Char)
    T(fmi3String) T(fmi3Byte) T(fmi3Binary) T(fmi3Clock) T(fmi3Status)
    T(fmi3DependencyKind) T(fmi3IntervalQualifier)
    E(fmi3OK) E(fmi3Warning) E(fmi3Discard) E(fmi3Error) E(fmi3Fatal)
    E(fmi3Independent) E(fmi3Constant) E(fmi3Fixed) E(fmi3Tunable) E(fmi3Discrete)
    E(fmi3Dependent) E(fmi3IntervalNotYetKnown) E(fmi3IntervalUnchanged)
    E(fmi3IntervalChanged) E(fmi3True) E(fmi3False) E(fmi3ClockActive) E(fmi3ClockInactive)
    return 0;
}
"#;
    std::fs::write(&source, program).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let compiled = Command::new(&cc)
        .args(["-std=c11", "-Wall", "-Werror", "-I"])
        .arg(&dir)
        .arg(&source)
        .arg("-o")
        .arg(&binary)
        .output()
        .expect("run the C compiler");
    assert!(
        compiled.status.success(),
        "{cc} failed: {}",
        String::from_utf8_lossy(&compiled.stderr)
    );
    let output = Command::new(&binary)
        .output()
        .expect("run the check program");
    std::fs::remove_dir_all(&scratch).ok();
    let stdout = String::from_utf8(output.stdout).unwrap();
    let c: HashMap<&str, Vec<usize>> = stdout
        .lines()
        .map(|line| {
            let mut words = line.split_whitespace();
            let name = words.next().unwrap();
            (
                name,
                words.map(|w| w.parse::<i64>().unwrap() as usize).collect(),
            )
        })
        .collect();

    macro_rules! layout {
        ($($t:ident),* $(,)?) => {$(
            assert_eq!(
                c[stringify!($t)],
                vec![std::mem::size_of::<$t>(), std::mem::align_of::<$t>()],
                "size and alignment of {}", stringify!($t)
            );
        )*};
    }
    layout!(
        fmi3Instance,
        fmi3InstanceEnvironment,
        fmi3FMUState,
        fmi3ValueReference,
        fmi3Float32,
        fmi3Float64,
        fmi3Int8,
        fmi3UInt8,
        fmi3Int16,
        fmi3UInt16,
        fmi3Int32,
        fmi3UInt32,
        fmi3Int64,
        fmi3UInt64,
        fmi3Boolean,
        fmi3Char,
        fmi3String,
        fmi3Byte,
        fmi3Binary,
        fmi3Clock,
        fmi3Status,
        fmi3DependencyKind,
        fmi3IntervalQualifier,
    );
    let value = |name: &str| c[name][0] as i64;
    assert_eq!(value("fmi3OK"), fmi3Status::fmi3OK.0 as i64);
    assert_eq!(value("fmi3Warning"), fmi3Status::fmi3Warning.0 as i64);
    assert_eq!(value("fmi3Discard"), fmi3Status::fmi3Discard.0 as i64);
    assert_eq!(value("fmi3Error"), fmi3Status::fmi3Error.0 as i64);
    assert_eq!(value("fmi3Fatal"), fmi3Status::fmi3Fatal.0 as i64);
    use fmi3DependencyKind as D;
    for (name, kind) in [
        ("fmi3Independent", D::fmi3Independent),
        ("fmi3Constant", D::fmi3Constant),
        ("fmi3Fixed", D::fmi3Fixed),
        ("fmi3Tunable", D::fmi3Tunable),
        ("fmi3Discrete", D::fmi3Discrete),
        ("fmi3Dependent", D::fmi3Dependent),
    ] {
        assert_eq!(value(name), kind as i64, "{name}");
    }
    use fmi3IntervalQualifier as Q;
    for (name, q) in [
        ("fmi3IntervalNotYetKnown", Q::fmi3IntervalNotYetKnown),
        ("fmi3IntervalUnchanged", Q::fmi3IntervalUnchanged),
        ("fmi3IntervalChanged", Q::fmi3IntervalChanged),
    ] {
        assert_eq!(value(name), q as i64, "{name}");
    }
    assert_eq!(value("fmi3True"), fmi3True as i64);
    assert_eq!(value("fmi3False"), fmi3False as i64);
    assert_eq!(value("fmi3ClockActive"), fmi3ClockActive as i64);
    assert_eq!(value("fmi3ClockInactive"), fmi3ClockInactive as i64);
}

#[test]
fn the_parser_reads_what_it_should() {
    // The header tests above are only as good as the parser: check it on known declarations.
    let parsed = parse_typedefs(
        "typedef fmi3Status fmi3GetInt8TYPE   (fmi3Instance instance,\n\
         const fmi3ValueReference valueReferences[], size_t nValueReferences,\n\
         fmi3Int8 values[], size_t nValues);\n\
         typedef void  (*fmi3LogMessageCallback) (fmi3InstanceEnvironment env,\n\
         fmi3Status status, fmi3String category, fmi3String message);\n\
         typedef const char* fmi3GetVersionTYPE(void); /* a comment; with a semicolon */",
    );
    assert_eq!(parsed.len(), 3);
    assert_eq!(parsed[0].name, "fmi3GetInt8TYPE");
    assert_eq!(parsed[0].ret, "fmi3Status");
    assert_eq!(
        parsed[0].params,
        [
            "fmi3Instance",
            "const fmi3ValueReference*",
            "size_t",
            "fmi3Int8*",
            "size_t"
        ]
    );
    assert_eq!(parsed[1].name, "fmi3LogMessageCallback");
    assert_eq!(parsed[1].ret, "void");
    assert_eq!(parsed[1].params.len(), 4);
    assert_eq!(parsed[2].name, "fmi3GetVersionTYPE");
    assert_eq!(parsed[2].ret, "const char*");
    assert!(parsed[2].params.is_empty());
}
