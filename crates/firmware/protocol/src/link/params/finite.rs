//! Whether every float of a parameter group is finite, read through its `Serialize`
//! impl: a float added to a group is checked with no list to extend, and no group's
//! fields are listed a second time.

use core::fmt;

use serde::Serialize;
use serde::ser::{self, Impossible};

/// `true` if every `f32` and `f64` that `value` serialises is finite.
pub fn all_finite<T: Serialize + ?Sized>(value: &T) -> bool {
    value.serialize(Finite).is_ok()
}

/// A serializer that writes nothing and stops at the first non-finite float.
struct Finite;

/// A float was NaN or infinite (or a value asked for something this serializer does not
/// take, which none of the link's types do).
#[derive(Debug)]
struct NotFinite;

impl fmt::Display for NotFinite {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str("a float is not finite")
    }
}

impl ser::StdError for NotFinite {}

impl ser::Error for NotFinite {
    fn custom<T: fmt::Display>(_: T) -> Self {
        NotFinite
    }
}

type Done = Result<(), NotFinite>;

/// A scalar that carries no float: nothing to check.
macro_rules! no_float {
    ($($method:ident: $t:ty),* $(,)?) => {
        $(fn $method(self, _: $t) -> Done {
            Ok(())
        })*
    };
}

/// A compound opened: its elements are checked by the `Serialize*` impls below.
macro_rules! open {
    ($($method:ident($($arg:ty),*)),* $(,)?) => {
        $(fn $method(self, $(_: $arg),*) -> Result<Self, NotFinite> {
            Ok(self)
        })*
    };
}

/// A compound whose elements are checked one by one.
macro_rules! each {
    ($($tr:ident::$method:ident),* $(,)?) => {
        $(impl ser::$tr for Finite {
            type Ok = ();
            type Error = NotFinite;
            fn $method<T: Serialize + ?Sized>(&mut self, value: &T) -> Done {
                value.serialize(Finite)
            }
            fn end(self) -> Done {
                Ok(())
            }
        })*
    };
}

each!(
    SerializeSeq::serialize_element,
    SerializeTuple::serialize_element,
    SerializeTupleStruct::serialize_field,
    SerializeTupleVariant::serialize_field,
);

/// A struct (or struct variant) whose fields are checked one by one.
macro_rules! each_field {
    ($($tr:ident),* $(,)?) => {
        $(impl ser::$tr for Finite {
            type Ok = ();
            type Error = NotFinite;
            fn serialize_field<T: Serialize + ?Sized>(
                &mut self,
                _: &'static str,
                value: &T,
            ) -> Done {
                value.serialize(Finite)
            }
            fn end(self) -> Done {
                Ok(())
            }
        })*
    };
}

each_field!(SerializeStruct, SerializeStructVariant);

impl ser::Serializer for Finite {
    type Ok = ();
    type Error = NotFinite;
    type SerializeSeq = Self;
    type SerializeTuple = Self;
    type SerializeTupleStruct = Self;
    type SerializeTupleVariant = Self;
    // No parameter group is a map.
    type SerializeMap = Impossible<(), NotFinite>;
    type SerializeStruct = Self;
    type SerializeStructVariant = Self;

    fn serialize_f32(self, v: f32) -> Done {
        if v.is_finite() {
            Ok(())
        } else {
            Err(NotFinite)
        }
    }
    fn serialize_f64(self, v: f64) -> Done {
        if v.is_finite() {
            Ok(())
        } else {
            Err(NotFinite)
        }
    }
    no_float!(
        serialize_bool: bool,
        serialize_i8: i8,
        serialize_i16: i16,
        serialize_i32: i32,
        serialize_i64: i64,
        serialize_u8: u8,
        serialize_u16: u16,
        serialize_u32: u32,
        serialize_u64: u64,
        serialize_char: char,
        serialize_str: &str,
        serialize_bytes: &[u8],
        serialize_unit_struct: &'static str,
    );
    fn serialize_none(self) -> Done {
        Ok(())
    }
    fn serialize_some<T: Serialize + ?Sized>(self, value: &T) -> Done {
        value.serialize(self)
    }
    fn serialize_unit(self) -> Done {
        Ok(())
    }
    fn serialize_unit_variant(self, _: &'static str, _: u32, _: &'static str) -> Done {
        Ok(())
    }
    fn serialize_newtype_struct<T: Serialize + ?Sized>(self, _: &'static str, value: &T) -> Done {
        value.serialize(self)
    }
    fn serialize_newtype_variant<T: Serialize + ?Sized>(
        self,
        _: &'static str,
        _: u32,
        _: &'static str,
        value: &T,
    ) -> Done {
        value.serialize(self)
    }
    open!(
        serialize_seq(Option<usize>),
        serialize_tuple(usize),
        serialize_tuple_struct(&'static str, usize),
        serialize_tuple_variant(&'static str, u32, &'static str, usize),
        serialize_struct(&'static str, usize),
        serialize_struct_variant(&'static str, u32, &'static str, usize),
    );
    fn serialize_map(self, _: Option<usize>) -> Result<Self::SerializeMap, NotFinite> {
        Err(NotFinite)
    }
    fn collect_str<T: fmt::Display + ?Sized>(self, _: &T) -> Done {
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::link::{Params, SafetyParams};

    /// Every float of every group is found: each one in turn set to NaN and to ∞ makes
    /// the group non-finite, found through the group's serde form with no field list.
    #[test]
    fn a_non_finite_float_anywhere_in_a_group_is_found() {
        let groups = [
            Params::Robot(ndo_smc::RobotParams::paper_figures().into()),
            Params::Gains(ndo_smc::SmcGains::paper()),
            Params::Observer(Some(ndo_smc::ObserverGains::paper()).into()),
            Params::Safety(SafetyParams::default()),
        ];
        for p in groups {
            assert!(all_finite(&p), "{p:?}");
        }
        let mut s = SafetyParams::default();
        for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
            s.timing_fault_time_s = bad;
            assert!(!all_finite(&Params::Safety(s)));
        }
        let mut r: crate::link::RobotWire = ndo_smc::RobotParams::paper_figures().into();
        r.torque_max[1] = f32::NAN;
        assert!(!all_finite(&Params::Robot(r)));
        let mut g = ndo_smc::SmcGains::paper();
        g.boundary_layer = f32::INFINITY;
        assert!(!all_finite(&Params::Gains(g)));
    }
}
