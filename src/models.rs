//! The generated models the application can run.

use generated::Model;

/// Every generated model, sorted by name.
pub fn all() -> &'static [&'static dyn Model] {
    // LIMITATION (temporary): `generated::all()` lands with the code generator; until then no
    // model is registered and `find_model` reports an empty list.
    &[]
}
