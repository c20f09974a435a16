//! The drawing area every figure draws on, and its error type.

use plotters::coord::Shift;
use plotters::prelude::*;

/// An SVG drawing area.
pub(super) type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;
/// A drawing step's result; the error is plotters' message.
pub(super) type DrawResult<T> = Result<T, String>;
