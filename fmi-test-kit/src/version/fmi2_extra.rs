//! FMI 2.0's own operations of the hostile session: the optional functions (derivatives,
//! cancel step) and the status getters.

use std::ffi::{c_char, c_int};
use std::ptr;

use fmi_abi::fmi2::{fmi2Status, fmi2StatusKind};

use crate::reader::Reader;
use crate::session::Session;
use crate::Fmi2;

/// [`Session::call`] of `$fp` (named without its prefix) on the current instance, with the
/// arguments after the instance.
macro_rules! c {
    ($s:ident, $fp:ident $(, $arg:expr)*) => {
        $s.call(&stringify!($fp)[4..], |f, c| unsafe { (f.$fp)(c $(, $arg)*).0 })
    };
}

// SAFETY (every `unsafe` block): one-element arrays and output locals of this function; the
// instance is checked by the FMU.
pub(super) fn optional_functions(s: &mut Session<Fmi2>, r: &mut Reader) {
    let which = r.byte() % 4;
    let vr = r.value_reference();
    let order: c_int = r.integer();
    let value = r.real();
    let mut out = 0.0;
    match which {
        0 => c!(s, fmi2SetRealInputDerivatives, &vr, 1, &order, &value),
        1 => c!(s, fmi2GetRealOutputDerivatives, &vr, 1, &order, &mut out),
        2 => {
            let (v, x) = (&vr, &value);
            c!(s, fmi2GetDirectionalDerivative, v, 1, v, 1, x, &mut out)
        }
        _ => c!(s, fmi2CancelStep),
    };
}

pub(super) fn status(s: &mut Session<Fmi2>, r: &mut Reader) {
    let which = r.byte() % 5;
    let kind = fmi2StatusKind(r.integer() & 7);
    let mut status_out = fmi2Status(0);
    let mut int_out: c_int = 0;
    let mut real_out = 0.0;
    let mut string_out: *const c_char = ptr::null();
    match which {
        0 => c!(s, fmi2GetStatus, kind, &mut status_out),
        1 => c!(s, fmi2GetRealStatus, kind, &mut real_out),
        2 => c!(s, fmi2GetIntegerStatus, kind, &mut int_out),
        3 => c!(s, fmi2GetBooleanStatus, kind, &mut int_out),
        _ => c!(s, fmi2GetStringStatus, kind, &mut string_out),
    };
}
