//! Build-script driver (prost-build style): generate one module per model file, skip the
//! unchanged ones, write only what changed, and an index that includes them all.
//!
//! ```no_run
//! // build.rs of the `generated` crate
//! let report = codegen::Config::new("../models", std::env::var("OUT_DIR").unwrap())
//!     .generator_fingerprint("build-script-hash")
//!     .run()
//!     .unwrap_or_else(|e| panic!("{e}"));
//! for path in &report.inputs {
//!     println!("cargo:rerun-if-changed={}", path.display());
//! }
//! ```
//!
//! A model is regenerated when the fingerprint of (model file text, generator fingerprint,
//! name) differs from the one recorded in its previous output's header
//! ([`crate::recorded_fingerprint`]); pass a generator fingerprint that changes whenever the
//! generator does (the `generated` build script hashes its own executable, which links the
//! generator and the modeler).

use crate::module::{generate_module, struct_name, CodegenError};
use crate::spec::{is_identifier, ModelSpec};
use crate::{fingerprint, recorded_fingerprint, write_if_changed};
use proc_macro2::{Ident, Literal, Span};
use quote::quote;
use std::path::{Path, PathBuf};

/// Names a model may not take: they are items of the `generated` crate root.
const RESERVED_MODEL_NAMES: &[&str] = &["model", "all", "by_name", "crate", "self", "super"];

/// File name of the index module in the output directory.
pub const INDEX_FILE: &str = "models.rs";

/// Where the model files are and where the generated modules go.
#[derive(Debug, Clone)]
pub struct Config {
    models_dir: PathBuf,
    out_dir: PathBuf,
    generator: String,
}

/// What a run did.
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Report {
    /// Every model found, sorted by name.
    pub models: Vec<String>,
    /// Models whose module was generated in this run (their input changed).
    pub generated: Vec<String>,
    /// Models skipped because their recorded fingerprint matched.
    pub unchanged: Vec<String>,
    /// Files and directories the output depends on (for `cargo:rerun-if-changed`).
    pub inputs: Vec<PathBuf>,
}

/// Why a run failed. `Display` is one line a developer can act on.
#[derive(Debug, thiserror::Error)]
pub enum BuildError {
    #[error("{}: {source}", path.display())]
    Io {
        path: PathBuf,
        #[source]
        source: std::io::Error,
    },
    /// The model file is invalid; `message` is the modeler's `file:line:col: ...` text.
    #[error("{message}")]
    Model { message: String },
    #[error("{}: {problem}", path.display())]
    Name { path: PathBuf, problem: String },
    #[error("{}: {source}", path.display())]
    Codegen {
        path: PathBuf,
        #[source]
        source: CodegenError,
    },
}

impl Config {
    /// Model files are `models_dir/*.toml`; modules go to `out_dir/NAME.rs`, the index to
    /// `out_dir/models.rs`.
    pub fn new(models_dir: impl Into<PathBuf>, out_dir: impl Into<PathBuf>) -> Self {
        Config {
            models_dir: models_dir.into(),
            out_dir: out_dir.into(),
            generator: String::new(),
        }
    }

    /// Identifies the generator build; part of every model's fingerprint.
    pub fn generator_fingerprint(mut self, fingerprint: impl Into<String>) -> Self {
        self.generator = fingerprint.into();
        self
    }

    /// Runs with the modeler: `modeler::load_model` then [`crate::lower::model_spec`].
    pub fn run(&self) -> Result<Report, BuildError> {
        self.run_with(&|path: &Path| {
            let model = modeler::load_model(path).map_err(|e| e.to_string())?;
            crate::lower::model_spec(&model).map_err(|e| e.to_string())
        })
    }

    /// The model files `models_dir/*.toml` as `(name, path)`, sorted by name.
    pub fn model_files(&self) -> Result<Vec<(String, PathBuf)>, BuildError> {
        let io = |source| BuildError::Io {
            path: self.models_dir.clone(),
            source,
        };
        let mut files: Vec<(String, PathBuf)> = Vec::new();
        for entry in std::fs::read_dir(&self.models_dir).map_err(io)? {
            let path = entry.map_err(io)?.path();
            if path.extension().and_then(|e| e.to_str()) != Some("toml") {
                continue;
            }
            let stem = path
                .file_stem()
                .and_then(|s| s.to_str())
                .ok_or_else(|| BuildError::Name {
                    path: path.clone(),
                    problem: "model file name is not valid UTF-8".into(),
                })?
                .to_string();
            files.push((stem, path));
        }
        files.sort();
        Ok(files)
    }

    /// Runs with a custom loader from a model file to its [`ModelSpec`] (tests use
    /// hand-built specs). The loader's error text is reported verbatim.
    pub fn run_with(
        &self,
        load: &dyn Fn(&Path) -> Result<ModelSpec, String>,
    ) -> Result<Report, BuildError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| BuildError::Io { path, source }
        };
        let files = self.model_files()?;
        std::fs::create_dir_all(&self.out_dir).map_err(io(&self.out_dir))?;
        let label = self
            .models_dir
            .file_name()
            .and_then(|s| s.to_str())
            .unwrap_or("models")
            .to_string();

        let mut report = Report {
            inputs: vec![self.models_dir.clone()],
            ..Report::default()
        };
        for (name, path) in &files {
            report.inputs.push(path.clone());
            report.models.push(name.clone());
            if !is_identifier(name) || RESERVED_MODEL_NAMES.contains(&name.as_str()) {
                return Err(BuildError::Name {
                    path: path.clone(),
                    problem: format!(
                        "the model name `{name}` (the file stem) must be a Rust identifier in \
                         snake_case and not one of {RESERVED_MODEL_NAMES:?}"
                    ),
                });
            }
            let text = std::fs::read_to_string(path).map_err(io(path))?;
            let fp = fingerprint(&[text.as_bytes(), self.generator.as_bytes(), name.as_bytes()]);
            let out = self.out_dir.join(format!("{name}.rs"));
            let previous = std::fs::read_to_string(&out).ok();
            if previous.as_deref().and_then(recorded_fingerprint) == Some(fp.as_str()) {
                report.unchanged.push(name.clone());
                continue;
            }
            let mut spec = load(path).map_err(|message| BuildError::Model { message })?;
            if spec.name != *name {
                return Err(BuildError::Name {
                    path: path.clone(),
                    problem: format!(
                        "the loader named the model `{}`, but its file stem is `{name}`",
                        spec.name
                    ),
                });
            }
            spec.source = format!("{label}/{name}.toml");
            let code = generate_module(&spec, &fp).map_err(|source| BuildError::Codegen {
                path: path.clone(),
                source,
            })?;
            write_if_changed(&out, &code).map_err(io(&out))?;
            report.generated.push(name.clone());
        }
        let index = index_source(&report.models).map_err(|source| BuildError::Codegen {
            path: self.out_dir.join(INDEX_FILE),
            source,
        })?;
        let index_path = self.out_dir.join(INDEX_FILE);
        write_if_changed(&index_path, &index).map_err(io(&index_path))?;
        Ok(report)
    }
}

/// The index module: includes every model's file (from `OUT_DIR`) and lists their unit
/// structs in `ALL`, sorted by name.
pub fn index_source(models: &[String]) -> Result<String, CodegenError> {
    let files = models.iter().map(|m| Literal::string(&format!("/{m}.rs")));
    let structs = models.iter().map(|m| {
        let module = Ident::new(m, Span::call_site());
        let s = Ident::new(&struct_name(m), Span::call_site());
        quote!(&#module::#s)
    });
    let count = Literal::usize_unsuffixed(models.len());
    let tokens = quote! {
        #( include!(concat!(env!("OUT_DIR"), #files)); )*

        /// Every generated model, sorted by name.
        static ALL: [&'static dyn crate::model::Model; #count] = [#(#structs),*];
    };
    let file: syn::File = syn::parse2(tokens).map_err(|e| CodegenError::Syntax {
        model: "(index)".into(),
        message: e.to_string(),
    })?;
    Ok(format!(
        "// @generated by {} {}: the index of the generated models. Do not edit by hand.\n\n{}",
        env!("CARGO_PKG_NAME"),
        env!("CARGO_PKG_VERSION"),
        prettyplease::unparse(&file)
    ))
}
