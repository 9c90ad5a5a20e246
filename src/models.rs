//! The generated models the application can run.

use generated::Model;

/// Every generated model, sorted by name (`generated::all()`).
pub fn all() -> &'static [&'static dyn Model] {
    generated::all()
}
