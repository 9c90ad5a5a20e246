//! `spinejump`: generated quadruped dynamics, an own interior-point solver, and the
//! co-optimization of a standing long jump with an elastic, preloaded, lockable spine.

mod model_cli;

use clap::{Args, Parser, Subcommand};
use spinejump::config::{parse_list, parse_param, ConfigError, HindKnee, RunConfig, SpringMode};
use spinejump::variant::Variant;
use std::path::PathBuf;
use std::process::ExitCode;

/// Command-line interface of `spinejump`.
#[derive(Debug, Parser)]
#[command(name = "spinejump", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Commands,
}

/// The subcommands.
#[derive(Debug, Subcommand)]
enum Commands {
    /// List, show and evaluate the generated models.
    Model {
        #[command(subcommand)]
        cmd: model_cli::ModelCommand,
    },
    /// Optimize one standing long jump and write summary.json, trajectory.csv, solution.json.
    Jump(JumpArgs),
    /// The paper's sample setup: rigid, hybrid (co-optimized spring) and hybrid with the
    /// paper's spring, beside the paper's numbers; outputs under out/paper/.
    Paper(PaperArgs),
    /// Time the sample setup from the static guess (rigid and hybrid), against the same solves with the factorization on one thread.
    Bench(BenchArgs),
    /// Solve the hybrid jump over a grid of fixed springs (k_s, l_rest); resumable,
    /// shardable (`--shard I/N`, then `spinejump sweep merge DIR...`).
    Sweep(SweepArgs),
    /// Draw a run directory's figures into RUN_DIR/figures/.
    Plot(PlotArgs),
    /// The fidelity study: rigid and hybrid under the default and each modelling variant
    /// (best of N starts each); writes DIR/report.md, study.csv, gains.svg/png/csv.
    Study(StudyArgs),
}

#[derive(Debug, Args)]
struct StudyArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Starts per model and variant (the same for both models). With 4 the rigid model at
    /// 230 N m ends at its lesser optimum (5.2265 m instead of 5.4709 m).
    #[arg(long, default_value_t = spinejump::study::DEFAULT_STARTS)]
    starts: usize,
    /// Seed of the random guesses.
    #[arg(long)]
    seed: Option<u64>,
    /// Comma-separated variants to run beside the default (default: all of them).
    #[arg(long = "variants", value_name = "A,B,...|all")]
    study_variants: Option<String>,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out/study")]
    out: PathBuf,
}

#[derive(Debug, Args)]
#[command(args_conflicts_with_subcommands = true)]
struct SweepArgs {
    #[command(subcommand)]
    cmd: Option<SweepCommand>,
    /// Stiffness axis `start:stop:count` (N/m, both ends included), e.g. 50:240:20.
    #[arg(long = "k", value_name = "START:STOP:COUNT")]
    k: Option<String>,
    /// Rest-length axis `start:stop:count` (m), e.g. 0.6:1.0:21.
    #[arg(long = "lrest", value_name = "START:STOP:COUNT")]
    lrest: Option<String>,
    /// Model with a spine (default hybrid, or the configuration file's model).
    #[arg(long)]
    model: Option<String>,
    #[command(flatten)]
    run: RunArgs,
    /// Starts of a point solved without a warm start (static guess, then random guesses).
    #[arg(long, default_value_t = 3)]
    starts: usize,
    /// Seed of the random guesses.
    #[arg(long)]
    seed: Option<u64>,
    /// Sweep directory (sweep.json, sweep.csv, figures/); rerunning resumes it.
    #[arg(long, value_name = "DIR", default_value = "out/sweep")]
    out: PathBuf,
    /// Worker threads (default: every core).
    #[arg(long)]
    jobs: Option<usize>,
    /// Run only the I-th (0-based) of N interleaved slices of the grid.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// No warm starts: every point from its own starts (to compare iterations).
    #[arg(long)]
    cold: bool,
    /// The co-optimized spring `K,L` to mark on the maps.
    #[arg(long, value_name = "K,L")]
    optimum: Option<String>,
}

#[derive(Debug, Subcommand)]
enum SweepCommand {
    /// Join shards' sweep directories into one sweep.csv (refuses mismatched sweeps).
    Merge {
        /// The shards' sweep directories.
        #[arg(required = true)]
        dirs: Vec<PathBuf>,
        /// Output directory.
        #[arg(long, value_name = "DIR", default_value = "out/sweep")]
        out: PathBuf,
        /// The co-optimized spring `K,L` to mark on the maps.
        #[arg(long, value_name = "K,L")]
        optimum: Option<String>,
    },
}

#[derive(Debug, Args)]
struct PlotArgs {
    /// A run directory written by `spinejump jump`.
    #[arg(value_name = "RUN_DIR")]
    dir: PathBuf,
}

/// Run options shared by `jump`, `paper` and `bench`; each overrides the configuration file.
#[derive(Debug, Args, Clone, Default)]
struct RunArgs {
    /// Run configuration (TOML; every key optional, see configs/sample.toml).
    #[arg(long, value_name = "FILE")]
    config: Option<PathBuf>,
    /// Event times T0,T1,T2,T3,T4 in seconds (start, fore liftoff, takeoff, spine release, lock).
    #[arg(long, value_name = "T0,T1,T2,T3,T4")]
    schedule: Option<String>,
    /// Transcription time step T_s (s).
    #[arg(long, value_name = "SECONDS")]
    time_step: Option<f64>,
    /// Initial posture: torso CoM x, z (m), pitch, fore and hind virtual-leg angles (deg).
    #[arg(long, value_name = "X,Z,THETA,ALPHA_F,ALPHA_H")]
    pose: Option<String>,
    /// Hind knee arrangement.
    #[arg(long, value_enum)]
    hind: Option<HindKnee>,
    /// Spine spring: `free` (co-optimized) or fixed `K,L` (N/m, m).
    #[arg(long, value_name = "free|K,L")]
    spring: Option<String>,
    /// Solver print level (0 silent .. 5 per-iteration log on stderr).
    #[arg(long)]
    print_level: Option<u8>,
    /// Solver iteration limit.
    #[arg(long)]
    max_iter: Option<usize>,
    /// Set a model parameter or constraint constant (repeatable), e.g. `--param tau_max=230`.
    #[arg(long = "param", value_name = "NAME=VALUE", long_help = param_help())]
    params: Vec<String>,
    /// A named modelling variant (repeatable; default none = the spec's conventions).
    #[arg(long = "variant", value_enum, value_name = "NAME")]
    variants: Vec<Variant>,
}

/// Every parameter name `--param` accepts: the constraint constants, then the generated
/// reduced models' parameters.
fn param_names() -> Vec<&'static str> {
    let mut names = Vec::new();
    for m in spinejump::models::all() {
        let info = m.info();
        if info.reduced {
            for p in info.params {
                if !names.contains(&p.name) {
                    names.push(p.name);
                }
            }
        }
    }
    names
}

fn param_help() -> String {
    let mut h = String::from(
        "Set a model parameter or constraint constant (repeatable), e.g. `--param tau_max=230`. \
         Unknown names are rejected before any solve.\n\nConstraint constants:\n",
    );
    for (name, doc) in spinejump::config::CONSTRAINT_PARAMS {
        h.push_str(&format!("  {name}: {doc}\n"));
    }
    h.push_str("\nModel parameters (SI units; `spinejump model list` shows each model's):\n  ");
    let constraint: Vec<&str> = spinejump::config::CONSTRAINT_PARAMS
        .iter()
        .map(|p| p.0)
        .collect();
    let model: Vec<&str> = param_names()
        .into_iter()
        .filter(|n| !constraint.contains(n))
        .collect();
    h.push_str(&model.join(", "));
    h
}

#[derive(Debug, Args)]
struct JumpArgs {
    /// Generated model (see `spinejump model list`).
    #[arg(long)]
    model: Option<String>,
    #[command(flatten)]
    run: RunArgs,
    /// Number of starts: the static guess, then random forward-moving guesses.
    #[arg(long)]
    starts: Option<usize>,
    /// Seed of the random guesses.
    #[arg(long)]
    seed: Option<u64>,
    /// Warm start from a previous run's output directory (its solution.json).
    #[arg(long, value_name = "DIR")]
    warm: Option<PathBuf>,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
}

#[derive(Debug, Args)]
struct PaperArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Starts per model (static guess + random guesses).
    #[arg(long, default_value_t = 4)]
    starts: usize,
    /// Seed of the random guesses.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "out/paper")]
    out: PathBuf,
    /// Skip the reduced 8 x 9 spring sweep (Fig. 4), the slowest part.
    #[arg(long)]
    no_sweep: bool,
    /// Also run these modelling variants (comma-separated, or `all`) and print their rows
    /// beside the default ones; two more solves per variant, each the best of the study's 8
    /// starts whatever `--starts` says (see `spinejump study`).
    #[arg(long = "variants", value_name = "A,B,...|all")]
    study_variants: Option<String>,
}

#[derive(Debug, Args)]
struct BenchArgs {
    #[command(flatten)]
    run: RunArgs,
    /// Repetitions per model (the median is reported).
    #[arg(long, default_value_t = 5)]
    repeat: usize,
    /// Also solve the identical NLP from the identical start with IPOPT and print both
    /// (needs a build with the cargo feature `ipopt`).
    #[arg(long)]
    vs_ipopt: bool,
    /// Also measure a warm-started sweep point (cold against warm-start recipes).
    #[arg(long)]
    sweep_point: bool,
    /// Also compare warm-start recipes (bound push, mu_init) on the rigid model.
    #[arg(long)]
    warm_recipes: bool,
}

/// The configuration: the file (or the defaults), then the flags.
fn configure(run: &RunArgs) -> Result<RunConfig, ConfigError> {
    let mut c = match &run.config {
        Some(path) => RunConfig::from_file(path)?,
        None => RunConfig::default(),
    };
    if let Some(s) = &run.schedule {
        c.schedule.times = parse_list::<5>("--schedule", s)?;
    }
    if let Some(ts) = run.time_step {
        c.schedule.time_step = ts;
    }
    if let Some(p) = &run.pose {
        let [x, z, th, af, ah] = parse_list::<5>("--pose", p)?;
        c.pose.x = x;
        c.pose.z = z;
        c.pose.theta_deg = th;
        c.pose.alpha_f_deg = af;
        c.pose.alpha_h_deg = ah;
    }
    if let Some(h) = run.hind {
        c.pose.hind_knee = h;
    }
    if let Some(s) = &run.spring {
        if s.trim() == "free" {
            c.spring.mode = SpringMode::Free;
        } else {
            let [k, l] = parse_list::<2>("--spring", s).map_err(|_| {
                ConfigError::invalid(
                    "--spring",
                    format!("expects `free` or `K,L` (N/m, m), got {s:?}"),
                )
            })?;
            c.spring.mode = SpringMode::Fixed;
            c.spring.k_s = k;
            c.spring.l_rest = l;
        }
    }
    if let Some(p) = run.print_level {
        c.solver.print_level = p;
    }
    if let Some(m) = run.max_iter {
        c.solver.max_iter = m;
    }
    let names = param_names();
    for p in &run.params {
        let (name, value) = parse_param(p)?;
        c.set_param(&name, value, &names)?;
    }
    for v in &run.variants {
        if !c.variants.contains(v) {
            c.variants.push(*v);
        }
    }
    Ok(c)
}

fn jump(args: JumpArgs) -> Result<(), Box<dyn std::error::Error>> {
    let mut c = configure(&args.run)?;
    if let Some(m) = args.model {
        c.model = m;
    }
    if let Some(n) = args.starts {
        c.guess.starts = n;
    }
    if let Some(s) = args.seed {
        c.guess.seed = s;
    }
    if let Some(w) = args.warm {
        c.guess.warm_start = Some(w);
    }
    if let Some(o) = args.out {
        c.out = o;
    }
    let outcome = spinejump::run::run(&c).inspect_err(|e| {
        // A model that cannot stand in the sample posture may ship its own configuration
        // (`configs/revolute.toml`): say so when it was not given.
        // (Relative to the working directory: the repository when run from it.)
        let own = RunConfig::own_file(std::path::Path::new(""), &c.model);
        if let (spinejump::JumpError::Posture(_), None, Some(own)) = (e, &args.run.config, own) {
            eprintln!(
                "hint: {} is the {} model's own configuration (a posture it can stand in, its spring): add --config {}",
                own.display(),
                c.model,
                own.display()
            );
        }
    })?;
    spinejump::run::write(&outcome, &c.out)?;
    print!("{}", spinejump::output::table(&outcome.summary));
    println!("  outputs in {}", c.out.display());
    if !outcome.best().solution.status.is_success() {
        return Err(format!(
            "the solve ended with {:?} (best iterate written)",
            outcome.best().solution.status
        )
        .into());
    }
    Ok(())
}

fn paper(args: PaperArgs) -> Result<(), Box<dyn std::error::Error>> {
    let mut c = configure(&args.run)?;
    c.guess.starts = args.starts;
    c.guess.seed = args.seed;
    // Parse the variant list before any solve.
    let variants = args
        .study_variants
        .as_deref()
        .map(variant_list)
        .transpose()?;
    let report = spinejump::paper::run(&c, &args.out, !args.no_sweep)?;
    print!("{report}");
    if let Some(v) = variants {
        let rows = spinejump::paper::variant_rows(&c, &args.out, &v, &command_line())?;
        print!("{rows}");
    }
    Ok(())
}

fn bench(args: BenchArgs) -> Result<(), Box<dyn std::error::Error>> {
    let c = configure(&args.run)?;
    let report = spinejump::bench::run(&c, args.repeat.max(1), args.vs_ipopt)?;
    print!("{report}");
    if args.sweep_point {
        let b = spinejump::bench::measure_sweep_point(&c, args.repeat.max(1), args.vs_ipopt)?;
        print!(
            "\n{}",
            spinejump::bench::format_sweep_point(&b, args.repeat.max(1))
        );
    }
    if args.warm_recipes {
        let rows = spinejump::bench::measure_warm_recipes(&c)?;
        print!("\n{}", spinejump::bench::format_warm_recipes(&rows));
    }
    Ok(())
}

/// `all` or a comma-separated list of variant names.
fn variant_list(text: &str) -> Result<Vec<Variant>, ConfigError> {
    if text.trim() == "all" {
        Ok(Variant::ALL.to_vec())
    } else {
        spinejump::variant::parse_list("--variants", text)
    }
}

/// The command line as typed (for reports).
fn command_line() -> String {
    let mut args = std::env::args();
    let _ = args.next();
    std::iter::once("spinejump".to_string())
        .chain(args)
        .collect::<Vec<_>>()
        .join(" ")
}

fn study(args: StudyArgs) -> Result<(), Box<dyn std::error::Error>> {
    let mut c = configure(&args.run)?;
    if let Some(s) = args.seed {
        c.guess.seed = s;
    }
    let variants = match &args.study_variants {
        Some(v) => variant_list(v)?,
        None => Variant::ALL.to_vec(),
    };
    let o = spinejump::study::StudyOptions {
        base: c,
        starts: args.starts,
        variants,
        out: args.out.clone(),
        progress: true,
        command: command_line(),
    };
    let study = spinejump::study::run(&o)?;
    print!("{}", spinejump::study::table(&study));
    println!("  report in {}", args.out.join("report.md").display());
    Ok(())
}

fn run(cli: Cli) -> Result<(), Box<dyn std::error::Error>> {
    match cli.command {
        Commands::Model { cmd } => model_cli::run(cmd),
        Commands::Jump(a) => jump(a),
        Commands::Paper(a) => paper(a),
        Commands::Bench(a) => bench(a),
        Commands::Sweep(a) => sweep(a),
        Commands::Plot(a) => plot(a),
        Commands::Study(a) => study(a),
    }
}

fn optimum(text: &Option<String>) -> Result<Option<spinejump::figures::Optimum>, ConfigError> {
    text.as_deref()
        .map(|s| {
            parse_list::<2>("--optimum", s)
                .map(|[k_s, l_rest]| spinejump::figures::Optimum { k_s, l_rest })
        })
        .transpose()
}

fn sweep(args: SweepArgs) -> Result<(), Box<dyn std::error::Error>> {
    use spinejump::sweep::{self, Axis, Shard, SpringGrid, SweepError, SweepOptions};
    if let Some(SweepCommand::Merge {
        dirs,
        out,
        optimum: o,
    }) = args.cmd
    {
        let report = sweep::merge(&dirs, &out, optimum(&o)?, true)?;
        print!("{}", report.text());
        println!("  merged into {}", out.display());
        return Ok(());
    }
    let missing =
        |flag: &str| SweepError::Usage(format!("sweep: {flag} START:STOP:COUNT is required"));
    let grid = SpringGrid {
        k_s: Axis::parse("--k", args.k.as_deref().ok_or_else(|| missing("--k"))?)?,
        l_rest: Axis::parse(
            "--lrest",
            args.lrest.as_deref().ok_or_else(|| missing("--lrest"))?,
        )?,
    };
    let mut base = configure(&args.run)?;
    if args.run.config.is_none() {
        base.model = "hybrid".into();
    }
    if let Some(m) = args.model {
        base.model = m;
    }
    base.guess.starts = args.starts;
    if let Some(s) = args.seed {
        base.guess.seed = s;
    }
    let mut o = SweepOptions::new(base, grid, args.out.clone());
    if let Some(j) = args.jobs {
        o.jobs = j;
    }
    if let Some(s) = &args.shard {
        o.shard = Shard::parse(s)?;
    }
    o.cold = args.cold;
    o.optimum = optimum(&args.optimum)?;
    o.progress = true;
    let report = sweep::run(&o)?;
    print!("{}", report.text());
    println!("  results in {}", args.out.join("sweep.csv").display());
    Ok(())
}

fn plot(args: PlotArgs) -> Result<(), Box<dyn std::error::Error>> {
    let report = spinejump::plot::plot_run_dir(&args.dir)?;
    print!("{}", report.text());
    Ok(())
}

/// Bad input (configuration, flags, model name, posture) is a usage error; the rest failures.
fn is_usage_error(err: &(dyn std::error::Error + 'static)) -> bool {
    use spinejump::JumpError;
    if err.downcast_ref::<ConfigError>().is_some() {
        return true;
    }
    if let Some(e) = err.downcast_ref::<spinejump::sweep::SweepError>() {
        return e.is_usage();
    }
    if err.downcast_ref::<spinejump::sweep::GridError>().is_some() {
        return true;
    }
    matches!(
        err.downcast_ref::<JumpError>(),
        Some(
            JumpError::Config(_)
                | JumpError::UnknownModel { .. }
                | JumpError::Posture(_)
                | JumpError::Unsupported { .. }
        )
    )
}

/// Rust ignores SIGPIPE, which turns a closed pipe (`spinejump jump | head`) into a panic at
/// the next print; a command-line tool should end quietly instead, as `cat` does.
fn restore_default_sigpipe() {
    #[cfg(unix)]
    // SAFETY: called once at start-up before any thread exists; SIG_DFL is a valid action.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
}

fn main() -> ExitCode {
    restore_default_sigpipe();
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        Err(err) => {
            // Help and version go to stdout with success; usage errors exit with 2.
            let code = if err.use_stderr() { 2 } else { 0 };
            let _ = err.print();
            return ExitCode::from(code);
        }
    };
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(err) => {
            eprintln!("error: {err}");
            ExitCode::from(if is_usage_error(err.as_ref()) { 2 } else { 1 })
        }
    }
}
