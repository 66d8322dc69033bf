//! The function tables of both versions: one field per C function, named like it and typed by
//! `fmi_abi`'s `…TYPE` alias, filled from the symbols an FMU crate exports at its root
//! ([`crate::fmi2_functions!`], [`crate::fmi3_functions!`]). Both the structs and the macros
//! that fill them are made from `fmi_abi`'s list of each version's functions.

/// Expands the function list of one version (`fmi_abi::fmi2_function_list!`,
/// `fmi_abi::fmi3_function_list!`) into its struct or into a filled table.
#[doc(hidden)]
#[macro_export]
macro_rules! __table {
    ([$($mode:tt)*] [$($_f:ident $c:ident: $t:ident $(as $by:ident)? => $_allowed:expr),+ $(,)?]) => {
        $crate::__table!(@ $($mode)* [$($c: $t $($by)?),+]);
    };
    (@ struct $name:ident $abi:ident [$($c:ident: $t:ident $($by:ident)?),+]) => {
        #[doc = concat!("Every `", stringify!($abi), "…` function of one FMU, as exported by its crate.")]
        #[allow(non_snake_case)]
        #[derive(Clone, Copy)]
        pub struct $name {
            $(pub $c: $crate::fmi_abi::$abi::$t,)+
        }
    };
    (@ fill $name:ident $abi:ident $fmu:ident [$($c:ident: $t:ident $($by:ident)?),+]) => {
        $crate::$name {
            $($c: $crate::__table!(@ field $fmu::$c: $crate::fmi_abi::$abi::$t $(, $by)?),)+
        }
    };
    // A symbol that coerces to its `…TYPE`.
    (@ field $symbol:path: $t:ty) => {
        $symbol
    };
    // A symbol that takes a C enum by value: its exported signature spells `fmi_abi`'s
    // transparent `int` wrapper as a plain `c_int`, the same C ABI; taken by address.
    (@ field $symbol:path: $t:ty, $by:ident) => {
        // SAFETY: the exported function has this type's C signature; only a parameter
        // spelled `c_int` is a `#[repr(transparent)]` wrapper of `c_int` here.
        unsafe { std::mem::transmute::<*const (), $t>($symbol as *const ()) }
    };
}

/// The [`Fmi2Functions`] of the FMU crate `$fmu` (an rlib that exports the 34 `fmi2…`
/// co-simulation symbols at its root).
#[macro_export]
macro_rules! fmi2_functions {
    ($fmu:ident) => {
        $crate::fmi_abi::fmi2_function_list!([$crate::__table] [fill Fmi2Functions fmi2 $fmu])
    };
}

/// The [`Fmi3Functions`] of the FMU crate `$fmu` (an rlib that exports the 75 `fmi3…`
/// symbols of `fmi3Functions.h` at its root).
#[macro_export]
macro_rules! fmi3_functions {
    ($fmu:ident) => {
        $crate::fmi_abi::fmi3_function_list!([$crate::__table] [fill Fmi3Functions fmi3 $fmu])
    };
}

fmi_abi::fmi2_function_list!([crate::__table] [struct Fmi2Functions fmi2]);
fmi_abi::fmi3_function_list!([crate::__table] [struct Fmi3Functions fmi3]);
