//! The generated rigid, hybrid and revolute models agree with the hand-written reference
//! physics the checker uses (two independent derivations of the same spec, and of the
//! revolute model file), and the assembled NLP's derivatives agree with finite differences of
//! its own values.

use rand::{Rng, SeedableRng};
use solver::Problem;
use spinejump::reference::{Body, Params};
use spinejump::Jump;

#[path = "jump_common.rs"]
mod common;

/// The model's jump with [`common::model_config`].
fn build(model: &str) -> Jump {
    Jump::build(&common::model_config(model)).unwrap()
}

#[test]
fn generated_functions_equal_the_reference_physics() {
    let mut rng = rand::rngs::StdRng::seed_from_u64(7);
    for model in ["rigid", "hybrid", "revolute"] {
        let j = build(model);
        let info = j.model.info();
        let body = Body::from_coordinates(info.coordinates).unwrap();
        let names: Vec<&str> = info.params.iter().map(|p| p.name).collect();
        let p = Params::from_named(&names, &j.params);
        let n = body.n();
        for _ in 0..20 {
            let mut r = |a: f64, b: f64| rng.random_range(a..b);
            let q: Vec<f64> = (0..n)
                .map(|i| if i == 3 { r(0.4, 0.6) } else { r(-0.5, 0.5) })
                .collect();
            let qd: Vec<f64> = (0..n).map(|_| r(-2.0, 2.0)).collect();
            let qdd: Vec<f64> = (0..n).map(|_| r(-5.0, 5.0)).collect();
            let ql = [r(-1.0, 1.0), r(0.1, 2.0), r(-1.0, 1.0), r(-2.0, -0.1)];
            let f = [r(-50.0, 50.0), r(0.0, 200.0), r(-50.0, 50.0), r(0.0, 200.0)];
            let fs = r(-50.0, 50.0);
            let spring = [r(1.0, 300.0), r(0.6, 1.0)];
            let got = j.dynamics_residual(&q, &qd, &qdd, &ql, &f, fs, &spring);
            let m = body.mass_matrix(&p, &q);
            let b = body.bias(&p, &q, &qd);
            let g = body.gravity(&p, &q);
            let gf = body.generalized_force(&p, &q, &ql, &f, fs);
            for i in 0..n {
                let want = (0..n).map(|k| m[i * n + k] * qdd[k]).sum::<f64>() + b[i] + g[i] - gf[i];
                assert!(
                    (got[i] - want).abs() < 1e-9 * (1.0 + want.abs()),
                    "{model} dynamics[{i}]: {} vs {want}",
                    got[i]
                );
            }
            let pts = j.geometry.points(&q, &ql, &j.params);
            let legs = body.legs(&p, &q, &ql);
            let want: Vec<f64> = legs
                .iter()
                .flat_map(|l| [l.hip, l.knee, l.foot])
                .flatten()
                .collect();
            for (a, b) in pts.iter().zip(&want) {
                assert!((a - b).abs() < 1e-12, "{model} points");
            }
            let tau = j.call(
                j.functions.joint_torques,
                &[("Q", &q), ("q", &ql), ("F", &f)],
            );
            let want = body.joint_torques(&p, &q, &ql, &f);
            for (a, b) in tau.iter().zip(&want) {
                assert!(
                    (a - b).abs() < 1e-9 * (1.0 + b.abs()),
                    "{model} torques {a} vs {b}"
                );
            }
            let c = j.geometry.torso(&q, &qd, &j.params);
            let want = body.torso(&p, &q, &qd);
            for (a, b) in c.iter().zip(&want) {
                assert!((a - b).abs() < 1e-12, "{model} torso {a} vs {b}");
            }
            let e = j.call(
                j.functions.energy,
                &[("Q", &q), ("Qd", &qd), ("spring", &spring)],
            );
            let (t, v) = body.energy(&p, &q, &qd);
            assert!(
                (e[0] - t).abs() < 1e-9 * (1.0 + t) && (e[1] - v).abs() < 1e-9 * (1.0 + v.abs()),
                "{model} energy"
            );
        }
    }
}

/// Exact generated derivatives through the bindings: the NLP Jacobian and Hessian agree with
/// central differences of the NLP's own constraints and Lagrangian gradient.
#[test]
fn nlp_derivatives_match_finite_differences() {
    for model in ["rigid", "hybrid"] {
        let j = build(model);
        let nlp = &j.nlp;
        let (n, m) = (nlp.num_variables(), nlp.num_constraints());
        let mut x = spinejump::guess::random_guess(&j, &mut rand::rngs::StdRng::seed_from_u64(3));
        for (i, v) in x.iter_mut().enumerate() {
            *v += 1e-2 * ((i * 7919 % 13) as f64 / 13.0 - 0.5);
        }
        let js = nlp.jacobian_structure();
        let mut jv = vec![0.0; js.len()];
        nlp.jacobian_values(&x, &mut jv).unwrap();
        let mut dense = vec![0.0; n * m];
        for (&(r, c), v) in js.iter().zip(&jv) {
            dense[r * n + c] += v;
        }
        let lambda: Vec<f64> = (0..m).map(|i| ((i * 31 % 17) as f64 - 8.0) / 8.0).collect();
        let grad_l = |x: &[f64]| {
            let mut g = vec![0.0; n];
            nlp.gradient(x, &mut g).unwrap();
            let mut v = vec![0.0; js.len()];
            nlp.jacobian_values(x, &mut v).unwrap();
            for (&(r, c), v) in js.iter().zip(&v) {
                g[c] += lambda[r] * v;
            }
            g
        };
        let hs = nlp.hessian_structure();
        let mut hv = vec![0.0; hs.len()];
        nlp.hessian_values(&x, 1.0, &lambda, &mut hv).unwrap();
        let mut hd = vec![0.0; n * n];
        for (&(r, c), v) in hs.iter().zip(&hv) {
            assert!(r >= c, "Hessian entries are lower-triangular");
            hd[r * n + c] += v;
            if r != c {
                hd[c * n + r] += v;
            }
        }
        let (mut cp, mut cm) = (vec![0.0; m], vec![0.0; m]);
        let (mut jw, mut hw) = (0.0f64, 0.0f64);
        for c in 0..n {
            let h = 1e-6;
            let mut xp = x.clone();
            xp[c] += h;
            nlp.constraints(&xp, &mut cp).unwrap();
            let gp = grad_l(&xp);
            xp[c] -= 2.0 * h;
            nlp.constraints(&xp, &mut cm).unwrap();
            let gm = grad_l(&xp);
            for r in 0..m {
                let fd = (cp[r] - cm[r]) / (2.0 * h);
                jw = jw.max((fd - dense[r * n + c]).abs() / (1.0 + fd.abs()));
            }
            for r in 0..n {
                let fd = (gp[r] - gm[r]) / (2.0 * h);
                hw = hw.max((fd - hd[r * n + c]).abs() / (1.0 + fd.abs()));
            }
        }
        assert!(jw < 1e-6, "{model}: Jacobian mismatch {jw:.3e}");
        assert!(hw < 1e-5, "{model}: Hessian mismatch {hw:.3e}");
    }
}
