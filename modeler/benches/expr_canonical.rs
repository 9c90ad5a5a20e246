//! Canonicalizing the full elastic 5-link mass matrix (64 entries, angle sums such as
//! `q_1 + q_2 - theta`) and its Coriolis vector.
//! Run: `cargo bench -p modeler --bench expr_canonical`.

use criterion::{criterion_group, criterion_main, Criterion};

#[path = "fixtures/five_link.rs"]
mod five_link;

fn canonical_mass_matrix(c: &mut Criterion) {
    c.bench_function(
        "canonical 8x8 mass matrix of the elastic 5-link model",
        |b| {
            b.iter_batched(
                five_link::build,
                |mut model| {
                    let entries: Vec<_> = model.mass_matrix.iter().flatten().copied().collect();
                    model.arena.canonical_many(&entries).unwrap()
                },
                criterion::BatchSize::LargeInput,
            )
        },
    );
    c.bench_function(
        "canonical Coriolis vector b of the elastic 5-link model",
        |b| {
            b.iter_batched(
                || {
                    let mut model = five_link::build();
                    let bias = model.bias();
                    (model, bias)
                },
                |(mut model, bias)| model.arena.canonical_many(&bias).unwrap(),
                criterion::BatchSize::LargeInput,
            )
        },
    );
    c.bench_function(
        "build T and the Hessian M of the elastic 5-link model",
        |b| b.iter(five_link::build),
    );
}

criterion_group!(benches, canonical_mass_matrix);
criterion_main!(benches);
