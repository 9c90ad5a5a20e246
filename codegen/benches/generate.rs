//! Generation time of every model in `models/` with the release-built generator.
//!
//! Run: `cargo bench -p codegen --bench generate`. Goal: all models <= 2 s.
//! `generate_all_models` is the whole pipeline per model file (what the `generated` build
//! script does on a change): `modeler::load_model` (parse, mechanics, Euler-Lagrange,
//! canonical forms, derivatives) + lowering + Rust emission and formatting. The
//! `emit_only` group times the codegen part alone, one benchmark per model.

use criterion::{criterion_group, criterion_main, Criterion};
use std::hint::black_box;
use std::path::{Path, PathBuf};

fn model_files() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../models");
    let mut files: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("models/ exists")
        .map(|e| e.expect("readable models/").path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    files.sort();
    files
}

fn generate(path: &Path) -> String {
    let model = modeler::load_model(path).unwrap_or_else(|e| panic!("{e}"));
    let spec = codegen::lower::model_spec(&model).unwrap_or_else(|e| panic!("{e}"));
    codegen::generate_module(&spec, "bench").unwrap_or_else(|e| panic!("{e}"))
}

fn bench(c: &mut Criterion) {
    let files = model_files();
    let mut g = c.benchmark_group("generation");
    g.sample_size(10);
    g.bench_function("generate_all_models", |b| {
        b.iter(|| {
            for f in &files {
                black_box(generate(f));
            }
        })
    });
    g.finish();

    let mut g = c.benchmark_group("emit_only");
    g.sample_size(10);
    for f in &files {
        let model = modeler::load_model(f).unwrap_or_else(|e| panic!("{e}"));
        let spec = codegen::lower::model_spec(&model).unwrap_or_else(|e| panic!("{e}"));
        let name = spec.name.clone();
        g.bench_function(&name, |b| {
            b.iter(|| black_box(codegen::generate_module(black_box(&spec), "bench").unwrap()))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
