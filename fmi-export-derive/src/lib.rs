//! `#[derive(Variables)]`: the one declaration per variable of an `fmi-export` model.
//!
//! ```ignore
//! #[derive(Clone, Serialize, Deserialize, Variables)]
//! #[fmi(dependency_set(sources = ["gain", "y0"]))]
//! struct Integrator {
//!     /// integrand
//!     #[variable(causality = input, unit = "A", start = 1.0)]
//!     x: f64,
//!     #[variable(causality = output, depends_on = [], initial_depends_on = ["y0"])]
//!     y: f64,
//!     #[variable(causality = parameter, start = 2.0)]
//!     gain: f64,
//!     state_that_is_no_variable: Vec<f64>,
//! }
//! ```
//!
//! Every field with `#[variable(...)]` is one scalar variable; its Rust type gives the FMI
//! type (`f64` Real, `i32` Integer, `bool` Boolean), its doc comment the description, its
//! position among the variables the value reference (0, 1, 2, ...). Keys: `name` (default: the
//! field name), `causality` (`input`, `output`, `parameter`, `calculated_parameter`, `local`),
//! `variability` (default: `fixed` for parameters, `continuous` otherwise), `initial` (default:
//! `exact` for parameters, `calculated` for outputs, calculated parameters and locals, none for
//! inputs), `start`, `min`, `max` (expressions), `unit`, `display_unit`, `quantity` (strings),
//! `depends_on` and `initial_depends_on` (a list of variable names, or the name of a
//! `dependency_set` declared on the struct; absent means "may depend on every known"),
//! `derivative` (the name of the continuous state this variable is the derivative of, as in
//! `#[variable(name = "der(x)", causality = local, derivative = "x")]`).
//!
//! A field `#[tolerances] tolerances: fmi_export::ode::Tolerances` (no `#[variable]`) of a
//! continuous model stands for two tunable parameters, `rtol` and `atol`, the tolerances of the
//! solver that integrates the model (`fmi_export::ode`).
//!
//! Checked at compile time, each with an error pointing at the declaration: the
//! causality/variability combination and `initial` against the standard's table, start values
//! required or forbidden, continuous only for Reals, unique names, and that every dependency
//! names a declared variable. The rules that need the whole description (units, the
//! ModelStructure) are checked by the test that the FMI front end's export macro emits.
//!
//! Generated: `impl fmi_export::Variables` (the static table and get/set by value reference;
//! setters exist for inputs, parameters and variables with initial exact or approx, and
//! `set_state` for continuous states) and a
//! module `vr` with one `u32` constant per variable, named after it in upper case, characters
//! no identifier can hold as `_` (`plant_K` → `vr::PLANT_K`, `der(x)` → `vr::DER_X`).

#![forbid(unsafe_code)]

use std::collections::HashMap;
use std::str::FromStr;

use model_description::validate::{initial_case, InitialCase};
use model_description::{Causality, Initial, Variability};
use proc_macro::TokenStream;
use proc_macro2::{Span, TokenStream as Tokens};
use quote::{format_ident, quote};
use syn::{parse_macro_input, Data, DeriveInput, Expr, Fields, Ident, LitStr, Type};

#[proc_macro_derive(Variables, attributes(variable, fmi, tolerances))]
pub fn derive_variables(input: TokenStream) -> TokenStream {
    let input = parse_macro_input!(input as DeriveInput);
    match expand(&input) {
        Ok(tokens) => tokens.into(),
        Err(e) => e.to_compile_error().into(),
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Default)]
enum VarType {
    #[default]
    Real,
    Integer,
    Boolean,
}

/// A dependency list as written: names, or the name of a set.
enum DepsSpec {
    Names(Vec<LitStr>),
    Set(Ident),
}

/// A declaration; its `Default` has no key given yet (causality and variability as
/// placeholders the parser sets).
#[derive(Default)]
struct Decl {
    /// How the generated code reaches the value: `self.<access>`.
    access: Tokens,
    name: String,
    span: At,
    var_type: VarType,
    causality: Causality,
    variability: Variability,
    initial: Option<Initial>,
    start: Option<Expr>,
    min: Option<Expr>,
    max: Option<Expr>,
    unit: Option<LitStr>,
    display_unit: Option<LitStr>,
    quantity: Option<LitStr>,
    description: String,
    depends_on: Option<DepsSpec>,
    initial_depends_on: Option<DepsSpec>,
    /// The name of the state this variable is the derivative of.
    derivative: Option<LitStr>,
}

/// Where a declaration is, for its errors (the call site by default).
struct At(Span);

impl Default for At {
    fn default() -> Self {
        At(Span::call_site())
    }
}

fn err<T>(span: Span, message: impl std::fmt::Display) -> syn::Result<T> {
    Err(syn::Error::new(span, message))
}

/// `snake_case` keyword → the standard's camelCase spelling.
fn camel(word: &str) -> String {
    let mut parts = word.split('_');
    let first = parts.next().unwrap_or_default().to_string();
    parts.fold(first, |mut out, part| {
        let mut chars = part.chars();
        out.extend(chars.next().map(|c| c.to_ascii_uppercase()));
        out.extend(chars);
        out
    })
}

fn keyword<T: FromStr>(ident: &Ident) -> syn::Result<T>
where
    T::Err: std::fmt::Display,
{
    T::from_str(&camel(&ident.to_string())).map_err(|e| syn::Error::new(ident.span(), e))
}

fn var_type_of(ty: &Type) -> syn::Result<VarType> {
    if let Type::Path(p) = ty {
        if let Some(ident) = p.path.get_ident() {
            match ident.to_string().as_str() {
                "f64" => return Ok(VarType::Real),
                "i32" => return Ok(VarType::Integer),
                "bool" => return Ok(VarType::Boolean),
                _ => {}
            }
        }
    }
    err(
        syn::spanned::Spanned::span(ty),
        "a variable field must be f64 (Real), i32 (Integer) or bool (Boolean)",
    )
}

fn doc_text(attrs: &[syn::Attribute]) -> String {
    let lines: Vec<String> = (attrs.iter())
        .filter(|attr| attr.path().is_ident("doc"))
        .filter_map(|attr| match &attr.meta {
            syn::Meta::NameValue(syn::MetaNameValue {
                value:
                    Expr::Lit(syn::ExprLit {
                        lit: syn::Lit::Str(s),
                        ..
                    }),
                ..
            }) => Some(s.value().trim().to_string()),
            _ => None,
        })
        .filter(|line| !line.is_empty())
        .collect();
    lines.join(" ")
}

fn parse_deps(meta: &syn::meta::ParseNestedMeta) -> syn::Result<DepsSpec> {
    let value = meta.value()?;
    if value.peek(syn::token::Bracket) {
        let content;
        syn::bracketed!(content in value);
        let names = content.parse_terminated(|p| p.parse::<LitStr>(), syn::Token![,])?;
        Ok(DepsSpec::Names(names.into_iter().collect()))
    } else {
        Ok(DepsSpec::Set(value.parse()?))
    }
}

fn parse_field(field: &syn::Field) -> syn::Result<Option<Decl>> {
    let Some(attr) = field.attrs.iter().find(|a| a.path().is_ident("variable")) else {
        return Ok(None);
    };
    let ident = field.ident.clone().expect("named field");
    let span = ident.span();
    let mut d = Decl {
        access: quote!(#ident),
        name: ident.to_string(),
        span: At(span),
        var_type: var_type_of(&field.ty)?,
        description: doc_text(&field.attrs),
        ..Decl::default()
    };
    let mut causality: Option<Causality> = None;
    let mut variability = None;
    let mut initial = None;
    attr.parse_nested_meta(|meta| {
        let key = meta
            .path
            .get_ident()
            .map(|i| i.to_string())
            .unwrap_or_default();
        match key.as_str() {
            "name" => {
                let lit = meta.value()?.parse::<LitStr>()?;
                (d.name, d.span.0) = (lit.value(), lit.span());
            }
            "causality" => causality = Some(keyword(&meta.value()?.parse()?)?),
            "variability" => variability = Some(keyword(&meta.value()?.parse()?)?),
            "initial" => initial = Some(keyword(&meta.value()?.parse()?)?),
            "start" => d.start = Some(meta.value()?.parse::<Expr>()?),
            "min" => d.min = Some(meta.value()?.parse::<Expr>()?),
            "max" => d.max = Some(meta.value()?.parse::<Expr>()?),
            "unit" => d.unit = Some(meta.value()?.parse::<LitStr>()?),
            "display_unit" => d.display_unit = Some(meta.value()?.parse::<LitStr>()?),
            "quantity" => d.quantity = Some(meta.value()?.parse::<LitStr>()?),
            "depends_on" => d.depends_on = Some(parse_deps(&meta)?),
            "initial_depends_on" => d.initial_depends_on = Some(parse_deps(&meta)?),
            "derivative" => d.derivative = Some(meta.value()?.parse::<LitStr>()?),
            _ => return Err(meta.error(format!("unknown variable key `{key}`"))),
        }
        Ok(())
    })?;
    let Some(causality) = causality else {
        return err(span, "a variable needs `causality = ...`");
    };
    d.causality = causality;
    d.variability = variability.unwrap_or(match causality {
        Causality::Parameter | Causality::CalculatedParameter => Variability::Fixed,
        _ => Variability::Continuous,
    });
    d.initial = initial.or(match causality {
        Causality::Parameter => Some(Initial::Exact),
        Causality::Output | Causality::CalculatedParameter | Causality::Local => {
            Some(Initial::Calculated)
        }
        // structuralParameter (FMI 3.0 only) fails the FMI 2.0 table in `check_rules`.
        Causality::Input | Causality::Independent | Causality::StructuralParameter => None,
    });
    check_rules(&d)?;
    Ok(Some(d))
}

/// The two tunable parameters `rtol` and `atol` that a field `#[tolerances] name: Tolerances`
/// (`fmi_export::ode::Tolerances`) stands for: the solver tolerances of a continuous model.
fn tolerance_decls(field: &syn::Field) -> syn::Result<Option<[Decl; 2]>> {
    let Some(attr) = field.attrs.iter().find(|a| a.path().is_ident("tolerances")) else {
        return Ok(None);
    };
    if !matches!(attr.meta, syn::Meta::Path(_)) {
        return err(
            syn::spanned::Spanned::span(attr),
            "`#[tolerances]` takes no arguments",
        );
    }
    let ident = field.ident.clone().expect("named field");
    let span = ident.span();
    let decl = |name: &str, part: &str, min: Expr, max: Option<Expr>, description: &str| {
        let part = Ident::new(part, span);
        Decl {
            causality: Causality::Parameter,
            variability: Variability::Tunable,
            initial: Some(Initial::Exact),
            start: Some(syn::parse_quote!(::fmi_export::ode::Tolerances::DEFAULT.#part)),
            min: Some(min),
            max,
            description: description.to_string(),
            access: quote!(#ident.#part),
            name: name.to_string(),
            span: At(span),
            ..Decl::default()
        }
    };
    Ok(Some([
        decl(
            "rtol",
            "relative",
            syn::parse_quote!(::fmi_export::ode::Tolerances::MIN_RELATIVE),
            Some(syn::parse_quote!(::fmi_export::ode::Tolerances::MAX_RELATIVE)),
            "Relative tolerance of the error-controlled solver that integrates the model within each step",
        ),
        decl(
            "atol",
            "absolute",
            syn::parse_quote!(0.0),
            None,
            "Absolute tolerance (> 0) of the error-controlled solver that integrates the model within each step",
        ),
    ]))
}

/// The rules of the causality/variability/initial table (FMI 2.0 section 2.2.7, the same in
/// FMI 3.0) that one declaration alone decides.
fn check_rules(d: &Decl) -> syn::Result<()> {
    let Some(case) = initial_case(d.causality, d.variability) else {
        return err(
            d.span.0,
            format!(
                "`{}`: causality {} with variability {} is not allowed by the standard",
                d.name, d.causality, d.variability
            ),
        );
    };
    if d.causality == Causality::Independent {
        return err(d.span.0, "independent variables are not supported");
    }
    if let Some(initial) = d.initial {
        if !case.allowed().contains(&initial) {
            return err(
                d.span.0,
                format!(
                    "`{}`: initial = {initial} is not allowed for causality {} with variability {}",
                    d.name, d.causality, d.variability
                ),
            );
        }
    }
    let needs_start =
        case == InitialCase::D || matches!(d.initial, Some(Initial::Exact | Initial::Approx));
    match (&d.start, needs_start) {
        (None, true) => return err(d.span.0, format!("`{}` needs a start value", d.name)),
        (Some(_), false) => {
            return err(
                d.span.0,
                format!(
                    "`{}` is calculated (initial = calculated) and must not have a start value",
                    d.name
                ),
            )
        }
        _ => {}
    }
    let real = d.var_type == VarType::Real;
    let rule = if d.variability == Variability::Continuous && !real {
        "only Real variables can be continuous"
    } else if d.var_type == VarType::Boolean && (d.min.is_some() || d.max.is_some()) {
        "a Boolean has no min or max"
    } else if !real && (d.unit.is_some() || d.display_unit.is_some()) {
        "only Reals have units"
    } else if d.display_unit.is_some() && d.unit.is_none() {
        "a display_unit needs a unit"
    } else {
        return Ok(());
    };
    err(d.span.0, format!("`{}`: {rule}", d.name))
}

/// The struct's `dependency_set`s by name.
type DependencySets = HashMap<String, Vec<LitStr>>;

fn dependency_sets(attrs: &[syn::Attribute]) -> syn::Result<DependencySets> {
    let mut dependency_sets = HashMap::new();
    for attr in attrs.iter().filter(|a| a.path().is_ident("fmi")) {
        attr.parse_nested_meta(|meta| {
            if meta.path.is_ident("dependency_set") {
                meta.parse_nested_meta(|set| {
                    let name = set
                        .path
                        .get_ident()
                        .ok_or_else(|| set.error("expected a set name"))?
                        .to_string();
                    let DepsSpec::Names(names) = parse_deps(&set)? else {
                        return Err(set.error("a dependency set is a list of variable names"));
                    };
                    dependency_sets.insert(name, names);
                    Ok(())
                })
            } else {
                Err(meta.error("unknown `fmi` key (known: dependency_set)"))
            }
        })?;
    }
    Ok(dependency_sets)
}

/// `Some(tokens)` or `None` in the generated code.
fn opt(value: Option<impl quote::ToTokens>) -> Tokens {
    match value {
        Some(t) => quote!(::core::option::Option::Some(#t)),
        None => quote!(::core::option::Option::None),
    }
}

fn value_tokens(var_type: VarType, expr: &Expr) -> Tokens {
    let variant = format_ident!("{var_type:?}");
    quote!(::fmi_export::Value::#variant(#expr))
}

fn enum_tokens<T: std::fmt::Debug>(type_name: &str, value: T) -> Tokens {
    let ty = format_ident!("{type_name}");
    let variant = format_ident!("{}", format!("{value:?}"));
    quote!(::fmi_export::#ty::#variant)
}

/// The names a dependency list resolves to, each checked to be a declared variable.
fn resolve_deps(
    spec: &Option<DepsSpec>,
    names: &[String],
    sets: &DependencySets,
) -> syn::Result<Tokens> {
    let list = match spec {
        None => return Ok(quote!(::fmi_export::Dependencies::AllKnowns)),
        Some(DepsSpec::Names(list)) => list,
        Some(DepsSpec::Set(set)) => match sets.get(&set.to_string()) {
            Some(list) => list,
            None => {
                return err(
                    set.span(),
                    format!("no dependency_set `{set}` is declared on the struct"),
                )
            }
        },
    };
    for lit in list {
        if !names.contains(&lit.value()) {
            return err(
                lit.span(),
                format!("dependency `{}` is not a declared variable", lit.value()),
            );
        }
    }
    Ok(quote!(::fmi_export::Dependencies::On(&[#(#list),*])))
}

/// The `vr` constant of a variable name: upper case, each run of characters that cannot be in
/// an identifier one `_` (`der(x)` → `DER_X`, `plant.K` → `PLANT_K`).
fn const_name(name: &str) -> String {
    let mut out = String::new();
    for c in name.chars() {
        if c.is_ascii_alphanumeric() || c == '_' {
            out.push(c.to_ascii_uppercase());
        } else if !out.ends_with('_') {
            out.push('_');
        }
    }
    let out = out.trim_end_matches('_');
    match out.chars().next() {
        Some(c) if c.is_ascii_digit() => format!("_{out}"),
        None => "_".to_string(),
        _ => out.to_string(),
    }
}

/// Checks every `derivative = "x"`: the derivative and its state are continuous Reals, the
/// state is declared and has one derivative. Returns the states' value references in the
/// order of their derivatives.
fn check_derivatives(decls: &[Decl], names: &[String]) -> syn::Result<Vec<u32>> {
    let continuous_real =
        |d: &Decl| d.var_type == VarType::Real && d.variability == Variability::Continuous;
    let mut states: Vec<u32> = Vec::new();
    for d in decls {
        let Some(state) = &d.derivative else { continue };
        let name = state.value();
        let problem = match names.iter().position(|n| *n == name) {
            None => format!("derivative `{name}` is not a declared variable"),
            Some(p) if !continuous_real(d) || !continuous_real(&decls[p]) => {
                format!(
                    "`{}` and its state `{name}` must both be continuous Reals",
                    d.name
                )
            }
            Some(p) if decls[p].derivative.is_some() || names[p] == d.name => {
                format!("`{name}` is a derivative itself; only first-order states are supported")
            }
            Some(p) if states.contains(&(p as u32)) => {
                format!("state `{name}` has two derivatives")
            }
            Some(p) => {
                states.push(p as u32);
                continue;
            }
        };
        return err(state.span(), problem);
    }
    Ok(states)
}

fn expand(input: &DeriveInput) -> syn::Result<Tokens> {
    let Data::Struct(data) = &input.data else {
        return err(
            input.ident.span(),
            "Variables can be derived for structs only",
        );
    };
    let Fields::Named(fields) = &data.fields else {
        return err(
            input.ident.span(),
            "Variables needs a struct with named fields",
        );
    };
    let sets = dependency_sets(&input.attrs)?;
    let mut decls = Vec::new();
    let mut tolerances = None;
    for field in &fields.named {
        if let Some(decl) = parse_field(field)? {
            decls.push(decl);
        }
        if let Some(pair) = tolerance_decls(field)? {
            if tolerances.is_some() {
                return err(
                    field.ident.as_ref().map_or(Span::call_site(), Ident::span),
                    "only one field can be `#[tolerances]`",
                );
            }
            tolerances = Some(decls.len() as u32);
            decls.extend(pair);
        }
    }
    let names: Vec<String> = decls.iter().map(|d| d.name.clone()).collect();
    for (i, d) in decls.iter().enumerate() {
        if names[..i].contains(&d.name) {
            return err(
                d.span.0,
                format!("variable name `{}` is declared twice", d.name),
            );
        }
    }
    let states = check_derivatives(&decls, &names)?;
    for list in sets.values() {
        resolve_deps(
            &Some(DepsSpec::Names(list.clone())),
            &names,
            &HashMap::new(),
        )?;
    }

    let mut entries = Vec::new();
    let mut vr_consts = Vec::new();
    let mut vr_names: Vec<String> = Vec::new();
    for (vr, d) in decls.iter().enumerate() {
        let vr = vr as u32;
        let name = &d.name;
        let var_type = enum_tokens("VarType", d.var_type);
        let causality = enum_tokens("Causality", d.causality);
        let variability = enum_tokens("Variability", d.variability);
        let initial = opt(d.initial.map(|i| enum_tokens("Initial", i)));
        let start = opt(d.start.as_ref().map(|expr| {
            let value = value_tokens(d.var_type, expr);
            quote!({
                fn start() -> ::fmi_export::Value {
                    #value
                }
                start as fn() -> ::fmi_export::Value
            })
        }));
        let bound = |b: &Option<Expr>| opt(b.as_ref().map(|expr| value_tokens(d.var_type, expr)));
        let (min, max) = (bound(&d.min), bound(&d.max));
        let unit = opt(d.unit.as_ref());
        let display_unit = opt(d.display_unit.as_ref());
        let quantity = opt(d.quantity.as_ref());
        let description = &d.description;
        let dependencies = resolve_deps(&d.depends_on, &names, &sets)?;
        let initial_dependencies = resolve_deps(&d.initial_depends_on, &names, &sets)?;
        let derivative = opt(d
            .derivative
            .as_ref()
            .map(|state| names.iter().position(|n| *n == state.value()).unwrap_or(0) as u32));
        entries.push(quote! {
            ::fmi_export::Variable {
                name: #name,
                value_reference: #vr,
                var_type: #var_type,
                causality: #causality,
                variability: #variability,
                initial: #initial,
                start: #start,
                min: #min,
                max: #max,
                unit: #unit,
                display_unit: #display_unit,
                quantity: #quantity,
                description: #description,
                dependencies: #dependencies,
                initial_dependencies: #initial_dependencies,
                derivative: #derivative,
            }
        });
        let const_name = const_name(&d.name);
        if vr_names.contains(&const_name) {
            return err(
                d.span.0,
                format!(
                    "`{}` and another variable both give the constant vr::{const_name}",
                    d.name
                ),
            );
        }
        let const_ident = Ident::new(&const_name, d.span.0);
        let doc = format!("Value reference of `{}`.", d.name);
        vr_consts.push(quote!(#[doc = #doc] pub const #const_ident: u32 = #vr;));
        vr_names.push(const_name);
    }

    // Inputs, parameters, and what the standard lets a host set before initialization (an
    // output or local with initial exact or approx, such as a state's start value).
    let settable = |d: &&Decl| {
        (matches!(d.causality, Causality::Input | Causality::Parameter)
            || matches!(d.initial, Some(Initial::Exact | Initial::Approx)))
            && d.variability != Variability::Constant
    };
    // The match arms `vr => ...` of the declarations `keep` accepts, in declaration order.
    let arms = |keep: &dyn Fn(usize, &Decl) -> bool, arm: fn(u32, &Tokens) -> Tokens| {
        (decls.iter().enumerate())
            .filter(|&(vr, d)| keep(vr, d))
            .map(|(vr, d)| arm(vr as u32, &d.access))
            .collect::<Vec<_>>()
    };
    let setter = |set: Ident, rust: &Tokens, keep: &dyn Fn(usize, &Decl) -> bool| {
        let set_arms = arms(
            keep,
            |vr, access| quote!(#vr => { self.#access = value; true }),
        );
        quote! {
            #[inline]
            #[allow(unreachable_code, unused_variables)]
            fn #set(&mut self, vr: u32, value: #rust) -> bool {
                match vr {
                    #(#set_arms)*
                    _ => false,
                }
            }
        }
    };
    let accessors = |t: VarType, rust: Tokens| {
        let get = format_ident!("get_{}", format!("{t:?}").to_lowercase());
        let set = format_ident!("set_{}", format!("{t:?}").to_lowercase());
        let get_arms = arms(
            &|_, d| d.var_type == t,
            |vr, access| quote!(#vr => ::core::option::Option::Some(self.#access),),
        );
        let setter = setter(set, &rust, &|_, d| d.var_type == t && settable(&d));
        quote! {
            #[inline]
            fn #get(&self, vr: u32) -> ::core::option::Option<#rust> {
                match vr {
                    #(#get_arms)*
                    _ => ::core::option::Option::None,
                }
            }
            #setter
        }
    };
    let real = accessors(VarType::Real, quote!(f64));
    let integer = accessors(VarType::Integer, quote!(i32));
    let boolean = accessors(VarType::Boolean, quote!(bool));
    let set_state = setter(format_ident!("set_state"), &quote!(f64), &|vr, _| {
        states.contains(&(vr as u32))
    });
    let tolerances = opt(tolerances.map(|rtol| {
        let atol = rtol + 1;
        quote!([#rtol, #atol])
    }));

    let ident = &input.ident;
    let vis = &input.vis;
    let (impl_generics, ty_generics, where_clause) = input.generics.split_for_impl();
    let module_doc =
        format!("Value references of the variables of [`{ident}`], in declaration order.");
    Ok(quote! {
        impl #impl_generics ::fmi_export::Variables for #ident #ty_generics #where_clause {
            const VARIABLES: &'static [::fmi_export::Variable] = &[#(#entries),*];
            const TOLERANCES: ::core::option::Option<[u32; 2]> = #tolerances;
            #set_state
            #real
            #integer
            #boolean
        }

        #[doc = #module_doc]
        #vis mod vr {
            #(#vr_consts)*
        }
    })
}
