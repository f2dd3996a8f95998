//! The value types of Get/Set, written once: what each one reads from and writes to a
//! model, and how a value is checked against its variable. [`crate::instance::Instance`]'s
//! `get` and `set` are generic over [`Value`]; the C ABIs only convert C arrays.

use crate::variables::{BaseType, Kind, Variable};
use crate::{Log, Model, ModelError};

/// How many ulps of the larger bound a Real may lie beyond its [min, max] and still
/// be taken as the bound without a warning (rounding in importers' interpolation).
pub const ROUNDING_ULPS: f64 = 4.0;

/// A value checked against its variable, ready to be set.
pub struct Admitted<T> {
    /// The value to set (a Real outside its range: clamped to it).
    pub value: T,
    /// Set when the given value was outside the variable's range: "name = x unit
    /// outside [min, max]" (the layer clamps an input with a warning and refuses a
    /// parameter).
    pub outside: Option<String>,
}

/// A Get/Set value type: FMI 2 Real/Integer/Boolean/String, FMI 3
/// Float64/Int32/Boolean/String.
pub trait Value: Clone + Default + std::fmt::Display + 'static {
    /// The table's base type of variables of this value type.
    const BASE: BaseType;
    /// The value of `b`.
    fn get<M: Model>(model: &M, b: M::Binding) -> Self;
    /// Hand `x` (already admitted) to the model.
    fn set<M: Model>(
        model: &mut M,
        b: M::Binding,
        x: &Self,
        log: &mut dyn Log,
    ) -> Result<(), ModelError>;
    /// Check `x` for `v` (of base type [`Value::BASE`]); `Err` = refused with this text.
    fn admit<B>(x: &Self, v: &Variable<B>) -> Result<Admitted<Self>, String> {
        let _ = v;
        Ok(Admitted {
            value: x.clone(),
            outside: None,
        })
    }
    /// Whether a value read from the model is usable (a Real: finite).
    fn is_valid(&self) -> bool {
        true
    }
    /// The independent variable `time` as this type (Float64 only).
    fn from_time(_t: f64) -> Option<Self> {
        None
    }
}

impl Value for f64 {
    const BASE: BaseType = BaseType::Real;
    fn get<M: Model>(model: &M, b: M::Binding) -> f64 {
        model.get_real(b)
    }
    fn set<M: Model>(
        m: &mut M,
        b: M::Binding,
        x: &f64,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        m.set_real(b, *x, log)
    }
    /// NaN/inf refused; beyond [min, max] by rounding (an importer's interpolation
    /// gives 100.00000000000001): taken as the bound, silently; further: clamped and
    /// reported.
    fn admit<B>(&x: &f64, v: &Variable<B>) -> Result<Admitted<f64>, String> {
        let Kind::Real { min, max, unit, .. } = v.kind else {
            unreachable!("checked base type")
        };
        if !x.is_finite() {
            return Err(format!("{} = {x} is not a finite number", v.name));
        }
        let slack = ROUNDING_ULPS * f64::EPSILON * min.abs().max(max.abs());
        let outside = (x < min - slack || x > max + slack)
            .then(|| format!("{} = {x} {unit} outside [{min}, {max}]", v.name));
        Ok(Admitted {
            value: x.clamp(min, max),
            outside,
        })
    }
    fn is_valid(&self) -> bool {
        self.is_finite()
    }
    fn from_time(t: f64) -> Option<f64> {
        Some(t)
    }
}

impl Value for i32 {
    const BASE: BaseType = BaseType::Integer;
    fn get<M: Model>(model: &M, b: M::Binding) -> i32 {
        model.get_integer(b)
    }
    fn set<M: Model>(
        m: &mut M,
        b: M::Binding,
        x: &i32,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        m.set_integer(b, *x, log)
    }
    fn admit<B>(&x: &i32, v: &Variable<B>) -> Result<Admitted<i32>, String> {
        let Kind::Integer { min, max, .. } = v.kind else {
            unreachable!("checked base type")
        };
        if x < min || x > max {
            return Err(format!("{} = {x} outside [{min}, {max}]", v.name));
        }
        Ok(Admitted {
            value: x,
            outside: None,
        })
    }
}

impl Value for bool {
    const BASE: BaseType = BaseType::Boolean;
    fn get<M: Model>(model: &M, b: M::Binding) -> bool {
        model.get_boolean(b)
    }
    fn set<M: Model>(
        m: &mut M,
        b: M::Binding,
        x: &bool,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        m.set_boolean(b, *x, log)
    }
}

impl Value for String {
    const BASE: BaseType = BaseType::String;
    fn get<M: Model>(model: &M, b: M::Binding) -> String {
        model.get_string(b)
    }
    fn set<M: Model>(
        m: &mut M,
        b: M::Binding,
        x: &String,
        log: &mut dyn Log,
    ) -> Result<(), ModelError> {
        m.set_string(b, x, log)
    }
    /// Values outside the variable's allowed list are refused.
    fn admit<B>(x: &String, v: &Variable<B>) -> Result<Admitted<String>, String> {
        let Kind::String { allowed, .. } = v.kind else {
            unreachable!("checked base type")
        };
        if !allowed.is_empty() && !allowed.contains(&x.as_str()) {
            return Err(format!("{} = {x:?}: must be one of {allowed:?}", v.name));
        }
        Ok(Admitted {
            value: x.clone(),
            outside: None,
        })
    }
}
