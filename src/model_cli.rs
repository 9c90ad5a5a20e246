//! `spinejump model ...`: list, show and evaluate the generated models.
//!
//! - `list`: every generated model with its coordinates, inputs and parameters;
//! - `show NAME [--latex]`: `M`, `b`, `g` as math, re-derived by the modeler from the model
//!   file text embedded in the generated module (`ModelInfo::source_text`);
//! - `eval NAME --q a,b,.. --qd a,b,.. [--param name=value ...]`: `M`, `b`, `g` at one state
//!   as JSON `{"M": [[..]], "b": [..], "g": [..]}` in SI units, through the generated code.

use std::fmt::Write as _;

use generated::{Model, ModelInfo};

/// Subcommands of `spinejump model`.
#[derive(Debug, clap::Subcommand)]
pub enum ModelCommand {
    /// List the generated models with their coordinates, inputs and parameters.
    List,
    /// Print the mass matrix M, the bias b and the gravity vector g of a model as math.
    Show {
        /// Model name (see `spinejump model list`).
        name: String,
        /// Print LaTeX instead of plain math.
        #[arg(long)]
        latex: bool,
    },
    /// Evaluate M, b, g at one state; prints JSON in SI units.
    Eval {
        /// Model name (see `spinejump model list`).
        name: String,
        /// Generalized coordinates Q, comma-separated, in the model's order.
        #[arg(long, allow_hyphen_values = true)]
        q: String,
        /// Generalized velocities Qd, comma-separated.
        #[arg(long, allow_hyphen_values = true)]
        qd: String,
        /// Override a parameter, `name=value` (repeatable).
        #[arg(long = "param", value_name = "NAME=VALUE", allow_hyphen_values = true)]
        params: Vec<String>,
    },
}

/// Run a `spinejump model` subcommand, printing to standard output.
pub fn run(cmd: ModelCommand) -> Result<(), Box<dyn std::error::Error>> {
    let text = match cmd {
        ModelCommand::List => list(),
        ModelCommand::Show { name, latex } => show(find(&name)?, latex)?,
        ModelCommand::Eval {
            name,
            q,
            qd,
            params,
        } => eval(find(&name)?, &q, &qd, &params)?,
    };
    print!("{text}");
    Ok(())
}

fn find(name: &str) -> Result<&'static dyn Model, String> {
    generated::by_name(name).ok_or_else(|| {
        let valid: Vec<&str> = generated::all().iter().map(|m| m.info().name).collect();
        format!("unknown model `{name}`; valid models: {}", valid.join(", "))
    })
}

/// The input blocks of a model's `dynamics` function: everything but `Q`, `Qd`, `Qdd`.
fn inputs(info: &ModelInfo) -> Vec<String> {
    let Some(dynamics) = info.function(generated::functions::DYNAMICS) else {
        return Vec::new();
    };
    info.functions[dynamics]
        .blocks
        .iter()
        .filter(|b| !matches!(b.name, "Q" | "Qd" | "Qdd"))
        .map(|b| format!("{} = [{}]", b.name, b.elements.join(", ")))
        .collect()
}

fn list() -> String {
    let mut out = String::new();
    for m in generated::all() {
        let info = m.info();
        let _ = writeln!(out, "{} ({})", info.name, info.source);
        let _ = writeln!(out, "  {}", info.doc);
        let _ = writeln!(
            out,
            "  kind: {}{}",
            if info.reduced {
                "reduced (massless driven legs)"
            } else {
                "full"
            },
            match info.spine {
                Some(s) => format!(
                    ", spine: {:?} {:?} on {} (locks {} / {}, spring {} / {})",
                    s.kind,
                    s.form,
                    info.coordinates[s.coordinate],
                    s.lock_initial,
                    s.lock_final,
                    s.stiffness,
                    s.rest
                ),
                None => String::new(),
            }
        );
        let _ = writeln!(out, "  coordinates: [{}]", info.coordinates.join(", "));
        let _ = writeln!(out, "  inputs: {}", inputs(info).join("; "));
        let params: Vec<String> = info
            .params
            .iter()
            .map(|p| match p.unit {
                "1" | "" => format!("{}={}", p.name, p.default),
                unit => format!("{}={} {unit}", p.name, p.default),
            })
            .collect();
        let _ = writeln!(out, "  parameters: {}", params.join(", "));
        let functions: Vec<&str> = info.functions.iter().map(|f| f.name).collect();
        let _ = writeln!(out, "  functions: {}", functions.join(", "));
    }
    out
}

fn show(m: &dyn Model, latex: bool) -> Result<String, Box<dyn std::error::Error>> {
    let info = m.info();
    let model = modeler::parse_model(info.name, info.source, info.source, info.source_text)?;
    let a = &model.arena;
    let print = |e| if latex { a.to_latex(e) } else { a.to_plain(e) };
    let n = model.coordinates.len();
    let mut out = String::new();
    if latex {
        let q: Vec<String> = model
            .coordinates
            .iter()
            .map(|c| modeler::expr::Arena::latex_symbol(c))
            .collect();
        let _ = writeln!(out, "% {}: Q = [{}]", info.name, q.join(", "));
        let _ = writeln!(out, "M = \\begin{{bmatrix}}");
        for (i, row) in model.mass_matrix.iter().enumerate() {
            let cells: Vec<String> = row.iter().map(|&e| print(e)).collect();
            let end = if i + 1 < n { " \\\\" } else { "" };
            let _ = writeln!(out, "  {}{end}", cells.join(" & "));
        }
        let _ = writeln!(out, "\\end{{bmatrix}}");
        for (label, terms) in [("b", &model.bias), ("g", &model.gravity)] {
            let cells: Vec<String> = terms.iter().map(|&e| print(e)).collect();
            let _ = writeln!(
                out,
                "{label} = \\begin{{bmatrix}} {} \\end{{bmatrix}}",
                cells.join(" \\\\ ")
            );
        }
    } else {
        let _ = writeln!(out, "{}: Q = [{}]", info.name, model.coordinates.join(", "));
        for i in 0..n {
            for j in 0..n {
                let _ = writeln!(out, "M[{i}][{j}] = {}", print(model.mass_matrix[i][j]));
            }
        }
        for (i, &e) in model.bias.iter().enumerate() {
            let _ = writeln!(out, "b[{i}] = {}", print(e));
        }
        for (i, &e) in model.gravity.iter().enumerate() {
            let _ = writeln!(out, "g[{i}] = {}", print(e));
        }
    }
    Ok(out)
}

/// Comma-separated numbers, exactly `n` of them.
fn numbers(what: &str, text: &str, info: &ModelInfo) -> Result<Vec<f64>, String> {
    let n = info.n_coordinates();
    let values: Vec<f64> = text
        .split(',')
        .map(|s| {
            let s = s.trim();
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| format!("--{what}: `{s}` is not a finite number"))
        })
        .collect::<Result<_, _>>()?;
    if values.len() != n {
        return Err(format!(
            "--{what}: model `{}` has {n} coordinates [{}], got {} values",
            info.name,
            info.coordinates.join(", "),
            values.len()
        ));
    }
    Ok(values)
}

fn eval(
    m: &dyn Model,
    q: &str,
    qd: &str,
    overrides: &[String],
) -> Result<String, Box<dyn std::error::Error>> {
    let info = m.info();
    let q = numbers("q", q, info)?;
    let qd = numbers("qd", qd, info)?;
    let mut params = info.default_params();
    for item in overrides {
        let (name, value) = item
            .split_once('=')
            .ok_or_else(|| format!("--param `{item}`: expected NAME=VALUE"))?;
        let index = info.param(name.trim()).ok_or_else(|| {
            let valid: Vec<&str> = info.params.iter().map(|p| p.name).collect();
            format!(
                "--param: model `{}` has no parameter `{}`; valid parameters: {}",
                info.name,
                name.trim(),
                valid.join(", ")
            )
        })?;
        params[index] = value
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("--param {name}: `{value}` is not a finite number"))?;
    }
    let n = info.n_coordinates();
    let mut mass = vec![0.0; n * n];
    let mut bias = vec![0.0; n];
    let mut gravity = vec![0.0; n];
    m.mass_matrix(&q, &params, &mut mass);
    m.bias(&q, &qd, &params, &mut bias);
    m.gravity(&q, &params, &mut gravity);
    let rows: Vec<&[f64]> = mass.chunks(n).collect();
    let json = serde_json::json!({ "M": rows, "b": bias, "g": gravity });
    Ok(format!("{json}\n"))
}
