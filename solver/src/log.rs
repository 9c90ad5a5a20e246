//! IPOPT-style per-iteration output on stderr.

use crate::IterationLog;

/// The column header (printed every ten lines).
pub(crate) fn print_header() {
    eprintln!("iter    objective    inf_pr   inf_du lg(mu)  ||d||  lg(rg) alpha_du alpha_pr  ls");
}

/// One row of the log.
pub(crate) fn print_line(l: &IterationLog) {
    let rg = if l.lg_rg.is_finite() {
        format!("{:5.1}", l.lg_rg)
    } else {
        "    -".to_string()
    };
    eprintln!(
        "{:4}{} {:14.7e} {:8.2e} {:8.2e} {:5.1} {:8.2e} {} {:8.2e} {:8.2e}{}{:3}",
        l.iter,
        if l.restoration { "r" } else { " " },
        l.objective,
        l.inf_pr,
        l.inf_du,
        l.lg_mu,
        l.d_norm,
        rg,
        l.alpha_du,
        l.alpha_pr,
        if l.soft_restoration { "s" } else { " " },
        l.ls
    );
}
