//! codegen: symbolic functions -> formatted, deterministic Rust source.
//!
//! The generator knows Rust syntax, not mechanics. Its input is a [`ModelSpec`]: metadata of
//! one model and its expressions in a hash-consed [`Graph`] (lowered from the modeler's
//! arena by [`lower`]). Its output is one Rust module per model, emitted as
//! `proc_macro2` tokens through `quote` (never by string concatenation) and formatted with
//! `prettyplease`:
//! - common-subexpression elimination: one `let` per node used more than once, in
//!   topological order, shared across all outputs of a function ([`emit`]);
//! - `sin`/`cos` of one argument computed once with `sin_cos` (through the generated crate's
//!   per-thread memory, `crate::model::sin_cos`), squares and cubes as
//!   products, unsuffixed literals (exact rationals printed as their nearest `f64`);
//! - byte-identical output for identical input: every map the generator iterates is
//!   ordered, and names follow emission order;
//! - a header saying the file is generated, by which generator, from which model file, and
//!   the input fingerprint that [`Config`] compares to skip unchanged models.
//!
//! Build scripts use [`Config`] (prost-build style); [`write_if_changed`] keeps `cargo build`
//! incremental by leaving unchanged files (and their mtimes) alone.

pub mod config;
pub mod emit;
pub mod graph;
pub mod lower;
pub mod module;
pub mod spec;

pub use config::{BuildError, Config, Report};
pub use graph::{Graph, Node, NodeId, Rational, Symbol};
pub use module::{generate_module, struct_name, CodegenError};
pub use spec::{BlockSpec, FunctionSpec, ModelSpec, ParamSpec, SpecError, SpineSpec};

use std::io;
use std::path::Path;

/// Writes `contents` to `path` unless the file already holds exactly these bytes.
/// Returns whether it wrote. Unchanged files keep their modification time, so cargo does
/// not recompile what includes them.
pub fn write_if_changed(path: &Path, contents: &str) -> io::Result<bool> {
    match std::fs::read(path) {
        Ok(old) if old == contents.as_bytes() => Ok(false),
        Ok(_) => std::fs::write(path, contents).map(|_| true),
        Err(e) if e.kind() == io::ErrorKind::NotFound => {
            std::fs::write(path, contents).map(|_| true)
        }
        Err(e) => Err(e),
    }
}

/// A 64-bit FNV-1a hash of `parts` (each length-prefixed, so part boundaries count), as 16
/// hex digits. Used to recognize unchanged generator inputs; not cryptographic.
pub fn fingerprint(parts: &[&[u8]]) -> String {
    const OFFSET: u64 = 0xcbf2_9ce4_8422_2325;
    const PRIME: u64 = 0x0000_0100_0000_01b3;
    let mut h = OFFSET;
    let mut eat = |bytes: &[u8]| {
        for &b in bytes {
            h ^= u64::from(b);
            h = h.wrapping_mul(PRIME);
        }
    };
    for p in parts {
        eat(&(p.len() as u64).to_le_bytes());
        eat(p);
    }
    format!("{h:016x}")
}

/// The input fingerprint recorded in the header of a file [`generate_module`] wrote, if
/// `text` is such a file.
pub fn recorded_fingerprint(text: &str) -> Option<&str> {
    text.lines()
        .take(8)
        .find_map(|l| l.strip_prefix(module::FINGERPRINT_PREFIX))
        .map(str::trim)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fingerprints_see_part_boundaries_and_content() {
        assert_eq!(fingerprint(&[b"ab"]), fingerprint(&[b"ab"]));
        assert_ne!(fingerprint(&[b"ab"]), fingerprint(&[b"a", b"b"]));
        assert_ne!(fingerprint(&[b"ab"]), fingerprint(&[b"ac"]));
        assert_eq!(fingerprint(&[]).len(), 16);
    }

    #[test]
    fn write_if_changed_writes_only_on_change() {
        let dir = std::env::temp_dir().join(format!("codegen-wic-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let f = dir.join("x.rs");
        let _ = std::fs::remove_file(&f);
        assert!(write_if_changed(&f, "a").unwrap());
        assert!(!write_if_changed(&f, "a").unwrap());
        assert!(write_if_changed(&f, "b").unwrap());
        assert_eq!(std::fs::read_to_string(&f).unwrap(), "b");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
