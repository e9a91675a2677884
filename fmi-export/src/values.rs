//! The four FMI value types as one definition: how fmi2Get*/fmi2Set* read, check and write a
//! variable of each, so that the eight value functions are one generic pair.

use crate::model::{Access, Bounds, Variable};
use model_description::VariableType;
use std::ffi::c_char;

/// One FMI value type: its C type, and how a variable of the table is read and written.
pub trait FmiType {
    /// The C type of the values (fmi2Real, fmi2Integer, ...).
    type C: Copy + std::fmt::Debug;
    const TYPE: VariableType;
    /// The names of its get and set functions.
    const GET: &'static str;
    const SET: &'static str;
    /// The value of a variable looked up as this type.
    fn get<M>(access: &Access<M>, model: &M) -> Self::C;
    /// Whether `x` may be given to a variable with these bounds.
    fn admits(bounds: &Bounds, x: Self::C) -> bool;
    /// Why `x` may not be given to `v`, if it may not.
    fn check<M>(v: &Variable<M>, x: Self::C) -> Result<(), String>;
    /// Writes a value that [`FmiType::check`] accepted (a variable without a setter is left).
    fn set<M>(access: &Access<M>, model: &mut M, x: Self::C);
}

/// The header's fmi2Boolean, fmi2True and fmi2False (checked against it in `api`).
pub type Fmi2Boolean = i32;
pub const FMI2_TRUE: Fmi2Boolean = 1;
pub const FMI2_FALSE: Fmi2Boolean = 0;
/// The header's fmi2String.
pub type Fmi2String = *const c_char;

/// fmi2True or fmi2False, the only values of an fmi2Boolean.
fn is_boolean(x: Fmi2Boolean) -> bool {
    x == FMI2_TRUE || x == FMI2_FALSE
}

pub struct Real;
pub struct Integer;
pub struct Boolean;
pub struct FmiString;

#[cold]
fn not_allowed<M>(v: &Variable<M>, x: impl std::fmt::Display, allowed: &str) -> String {
    format!(
        "{} = {x} is not allowed; allowed values are {allowed}",
        v.name
    )
}

#[inline]
fn check_number<M>(v: &Variable<M>, x: f64, shown: impl std::fmt::Display) -> Result<(), String> {
    if v.admits(x) {
        Ok(())
    } else if v.unit.is_empty() || v.unit == "1" {
        Err(not_allowed(
            v,
            shown,
            &format!("finite numbers in {}", v.range_text()),
        ))
    } else {
        let shown = if x.is_finite() {
            format!("{shown} {}", v.unit)
        } else {
            shown.to_string()
        };
        Err(not_allowed(
            v,
            shown,
            &format!("finite numbers in {} {}", v.range_text(), v.unit),
        ))
    }
}

impl FmiType for Real {
    type C = f64;
    const TYPE: VariableType = VariableType::Real;
    const GET: &'static str = "fmi2GetReal";
    const SET: &'static str = "fmi2SetReal";
    #[inline]
    fn get<M>(access: &Access<M>, model: &M) -> f64 {
        match access {
            Access::Real { get, .. } => get(model),
            _ => unreachable!("looked up as Real"),
        }
    }
    #[inline]
    fn admits(bounds: &Bounds, x: f64) -> bool {
        bounds.contains(x)
    }
    #[inline]
    fn check<M>(v: &Variable<M>, x: f64) -> Result<(), String> {
        check_number(v, x, x)
    }
    #[inline]
    fn set<M>(access: &Access<M>, model: &mut M, x: f64) {
        if let Access::Real { set: Some(set), .. } = access {
            set(model, x)
        }
    }
}

impl FmiType for Integer {
    type C = i32;
    const TYPE: VariableType = VariableType::Integer;
    const GET: &'static str = "fmi2GetInteger";
    const SET: &'static str = "fmi2SetInteger";
    fn get<M>(access: &Access<M>, model: &M) -> i32 {
        match access {
            Access::Integer { get, .. } => get(model),
            _ => unreachable!("looked up as Integer"),
        }
    }
    fn admits(bounds: &Bounds, x: i32) -> bool {
        bounds.contains(x as f64)
    }
    fn check<M>(v: &Variable<M>, x: i32) -> Result<(), String> {
        check_number(v, x as f64, x)
    }
    fn set<M>(access: &Access<M>, model: &mut M, x: i32) {
        if let Access::Integer { set: Some(set), .. } = access {
            set(model, x)
        }
    }
}

impl FmiType for Boolean {
    type C = Fmi2Boolean;
    const TYPE: VariableType = VariableType::Boolean;
    const GET: &'static str = "fmi2GetBoolean";
    const SET: &'static str = "fmi2SetBoolean";
    fn get<M>(access: &Access<M>, model: &M) -> Fmi2Boolean {
        match access {
            Access::Boolean { get, .. } => get(model) as Fmi2Boolean,
            _ => unreachable!("looked up as Boolean"),
        }
    }
    fn admits(_: &Bounds, x: Fmi2Boolean) -> bool {
        is_boolean(x)
    }
    fn check<M>(v: &Variable<M>, x: Fmi2Boolean) -> Result<(), String> {
        if is_boolean(x) {
            Ok(())
        } else {
            Err(not_allowed(v, x, "fmi2True (1) and fmi2False (0)"))
        }
    }
    fn set<M>(access: &Access<M>, model: &mut M, x: Fmi2Boolean) {
        if let Access::Boolean { set: Some(set), .. } = access {
            set(model, x != 0)
        }
    }
}

/// No model of this layer has String variables, so every lookup of one fails before these run.
impl FmiType for FmiString {
    type C = Fmi2String;
    const TYPE: VariableType = VariableType::String;
    const GET: &'static str = "fmi2GetString";
    const SET: &'static str = "fmi2SetString";
    fn get<M>(_: &Access<M>, _: &M) -> Fmi2String {
        std::ptr::null()
    }
    fn admits(_: &Bounds, _: Fmi2String) -> bool {
        true
    }
    fn check<M>(_: &Variable<M>, _: Fmi2String) -> Result<(), String> {
        Ok(())
    }
    fn set<M>(_: &Access<M>, _: &mut M, _: Fmi2String) {}
}

/// FMI 3.0's fmi3Boolean: a C `bool`, one byte, read as a byte so that a value other than 0
/// and 1 from an importer is refused instead of being undefined behaviour in Rust.
pub type Fmi3Boolean = u8;

/// FMI 3.0's names of the same values: fmi3Float64 is FMI 2.0's Real, fmi3Int32 its Integer;
/// only the function names and fmi3Boolean's width differ.
pub struct Float64;
pub struct Int32;
pub struct Boolean3;

impl FmiType for Float64 {
    type C = f64;
    const TYPE: VariableType = VariableType::Real;
    const GET: &'static str = "fmi3GetFloat64";
    const SET: &'static str = "fmi3SetFloat64";
    #[inline]
    fn get<M>(access: &Access<M>, model: &M) -> f64 {
        Real::get(access, model)
    }
    #[inline]
    fn admits(bounds: &Bounds, x: f64) -> bool {
        Real::admits(bounds, x)
    }
    #[inline]
    fn check<M>(v: &Variable<M>, x: f64) -> Result<(), String> {
        Real::check(v, x)
    }
    #[inline]
    fn set<M>(access: &Access<M>, model: &mut M, x: f64) {
        Real::set(access, model, x)
    }
}

impl FmiType for Int32 {
    type C = i32;
    const TYPE: VariableType = VariableType::Integer;
    const GET: &'static str = "fmi3GetInt32";
    const SET: &'static str = "fmi3SetInt32";
    fn get<M>(access: &Access<M>, model: &M) -> i32 {
        Integer::get(access, model)
    }
    fn admits(bounds: &Bounds, x: i32) -> bool {
        Integer::admits(bounds, x)
    }
    fn check<M>(v: &Variable<M>, x: i32) -> Result<(), String> {
        Integer::check(v, x)
    }
    fn set<M>(access: &Access<M>, model: &mut M, x: i32) {
        Integer::set(access, model, x)
    }
}

impl FmiType for Boolean3 {
    type C = Fmi3Boolean;
    const TYPE: VariableType = VariableType::Boolean;
    const GET: &'static str = "fmi3GetBoolean";
    const SET: &'static str = "fmi3SetBoolean";
    fn get<M>(access: &Access<M>, model: &M) -> Fmi3Boolean {
        match access {
            Access::Boolean { get, .. } => get(model) as Fmi3Boolean,
            _ => unreachable!("looked up as Boolean"),
        }
    }
    fn admits(_: &Bounds, x: Fmi3Boolean) -> bool {
        x <= 1
    }
    fn check<M>(v: &Variable<M>, x: Fmi3Boolean) -> Result<(), String> {
        if x <= 1 {
            Ok(())
        } else {
            Err(not_allowed(v, x, "fmi3True (1) and fmi3False (0)"))
        }
    }
    fn set<M>(access: &Access<M>, model: &mut M, x: Fmi3Boolean) {
        if let Access::Boolean { set: Some(set), .. } = access {
            set(model, x != 0)
        }
    }
}
