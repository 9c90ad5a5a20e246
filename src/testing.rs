//! Test double (unit tests only): the reference physics behind the generated-model trait,
//! with finite-difference derivatives and dense patterns. It lets the transcription be tested
//! before (and independently of) the generated models.

use crate::reference::{Body, Params};
use generated::{
    BlockInfo, FunctionInfo, JointKind, Model, ModelInfo, ParamInfo, SpineInfo, SpringForm,
};

pub struct RefModel {
    body: Body,
    info: &'static ModelInfo,
}

fn leak<T>(v: Vec<T>) -> &'static [T] {
    Box::leak(v.into_boxed_slice())
}

fn block(name: &'static str, offset: usize, elements: &[&'static str]) -> BlockInfo {
    BlockInfo {
        name,
        offset,
        elements: leak(elements.to_vec()),
    }
}

fn function(
    name: &'static str,
    blocks: Vec<(&'static str, Vec<&'static str>)>,
    outputs: Vec<&'static str>,
) -> FunctionInfo {
    let mut off = 0;
    let mut bs = Vec::new();
    for (n, els) in blocks {
        bs.push(block(n, off, &els));
        off += els.len();
    }
    let jac: Vec<(usize, usize)> = (0..outputs.len())
        .flat_map(|r| (0..off).map(move |c| (r, c)))
        .collect();
    let hess: Vec<(usize, usize)> = (0..off)
        .flat_map(|r| (0..=r).map(move |c| (r, c)))
        .collect();
    FunctionInfo {
        name,
        doc: "",
        blocks: leak(bs),
        n_args: off,
        outputs: leak(outputs),
        jacobian: leak(jac),
        hessian: leak(hess),
    }
}

impl RefModel {
    pub fn new(body: Body) -> &'static RefModel {
        let (name, coords, extra): (&str, Vec<&'static str>, Vec<(&'static str, f64)>) = match body
        {
            Body::Rigid => (
                "rigid",
                vec!["x", "z", "theta"],
                vec![("m_B", 22.5), ("I_B", 1.05), ("l_B", 0.8)],
            ),
            Body::Hybrid => (
                "hybrid",
                vec!["x_h", "z_h", "theta", "l_s"],
                vec![
                    ("m_f", 11.25),
                    ("m_h", 11.25),
                    ("I_f", 0.06),
                    ("I_h", 0.06),
                    ("l_f", 0.2),
                    ("l_h", 0.2),
                    ("l_s_min", 0.4),
                    ("l_s_max", 0.6),
                    ("k_s", 153.0),
                    ("l_rest", 0.7499),
                ],
            ),
            Body::Revolute => (
                "revolute",
                vec!["x_h", "z_h", "theta_h", "phi"],
                vec![
                    ("m_f", 11.25),
                    ("m_h", 11.25),
                    ("I_f", 0.075),
                    ("I_h", 0.075),
                    ("l_f", 0.4),
                    ("l_h", 0.4),
                    ("phi_init", 0.5),
                    ("phi_final", 0.0),
                    ("k_phi", 35.0),
                    ("phi_rest", -0.25),
                ],
            ),
        };
        let mut params: Vec<ParamInfo> = extra
            .into_iter()
            .map(|(n, d)| ParamInfo {
                name: n,
                unit: "",
                default: d,
                doc: "",
            })
            .collect();
        for (n, d) in [
            ("l_1", 0.34),
            ("l_2", 0.34),
            ("l_3", 0.34),
            ("l_4", 0.34),
            ("g", 9.81),
        ] {
            params.push(ParamInfo {
                name: n,
                unit: "",
                default: d,
                doc: "",
            });
        }
        let q = coords.clone();
        let qd: Vec<&'static str> = vec!["qd"; q.len()];
        let qdd: Vec<&'static str> = vec!["qdd"; q.len()];
        let legs = vec!["q_1", "q_2", "q_3", "q_4"];
        let forces = vec!["F_fx", "F_fz", "F_hx", "F_hz"];
        let mut dyn_blocks = vec![
            ("Q", q.clone()),
            ("Qd", qd.clone()),
            ("Qdd", qdd),
            ("q", legs.clone()),
            ("F", forces.clone()),
        ];
        if body != Body::Rigid {
            dyn_blocks.push(("F_s", vec!["F_s"]));
        }
        let mut fns = vec![
            function("dynamics", dyn_blocks, q.clone()),
            function(
                "points",
                vec![("Q", q.clone()), ("q", legs.clone())],
                vec!["p"; 12],
            ),
            function(
                "joint_torques",
                vec![("Q", q.clone()), ("q", legs.clone()), ("F", forces)],
                vec!["tau"; 4],
            ),
            function(
                "torso",
                vec![("Q", q.clone()), ("Qd", qd.clone())],
                vec!["p_cx", "p_cz", "v_cx", "v_cz"],
            ),
        ];
        let spine_names = match body {
            Body::Rigid => None,
            Body::Hybrid => Some((
                JointKind::Prismatic,
                ["l_s_min", "l_s_max", "k_s", "l_rest"],
            )),
            Body::Revolute => Some((
                JointKind::Revolute,
                ["phi_init", "phi_final", "k_phi", "phi_rest"],
            )),
        };
        let spine = if let Some((kind, [lock_initial, lock_final, stiffness, rest])) = spine_names {
            fns.push(function(
                "energy",
                vec![
                    ("Q", q.clone()),
                    ("Qd", qd),
                    ("spring", vec![stiffness, rest]),
                ],
                vec!["T", "V", "V_s"],
            ));
            fns.push(function(
                "spring_force",
                vec![("Q", q), ("spring", vec![stiffness, rest])],
                vec!["F_s"],
            ));
            Some(SpineInfo {
                coordinate: 3,
                kind,
                form: SpringForm::Explicit,
                lock_initial,
                lock_final,
                stiffness,
                rest,
            })
        } else {
            fns.push(function(
                "energy",
                vec![("Q", q), ("Qd", qd)],
                vec!["T", "V", "V_s"],
            ));
            None
        };
        let info = Box::leak(Box::new(ModelInfo {
            name: Box::leak(name.to_string().into_boxed_str()),
            source: "test double",
            doc: "reference physics with finite-difference derivatives",
            source_text: "",
            coordinates: leak(coords),
            reduced: true,
            params: leak(params),
            points: leak(vec![
                "hip_f", "knee_f", "foot_f", "hip_h", "knee_h", "foot_h",
            ]),
            spine,
            functions: leak(fns),
        }));
        Box::leak(Box::new(RefModel { body, info }))
    }

    fn p(&self, params: &[f64]) -> Params {
        let names: Vec<&str> = self.info.params.iter().map(|p| p.name).collect();
        Params::from_named(&names, params)
    }

    fn value(&self, function: usize, args: &[f64], params: &[f64], out: &mut [f64]) {
        let p = self.p(params);
        let n = self.body.n();
        let name = self.info.functions[function].name;
        let q = &args[..n];
        match name {
            "dynamics" => {
                let (qd, qdd) = (&args[n..2 * n], &args[2 * n..3 * n]);
                let ql: [f64; 4] = args[3 * n..3 * n + 4].try_into().unwrap();
                let f: [f64; 4] = args[3 * n + 4..3 * n + 8].try_into().unwrap();
                let fs = if self.body != Body::Rigid {
                    args[3 * n + 8]
                } else {
                    0.0
                };
                let m = self.body.mass_matrix(&p, q);
                let b = self.body.bias(&p, q, qd);
                let g = self.body.gravity(&p, q);
                let gf = self.body.generalized_force(&p, q, &ql, &f, fs);
                for i in 0..n {
                    out[i] =
                        (0..n).map(|j| m[i * n + j] * qdd[j]).sum::<f64>() + b[i] + g[i] - gf[i];
                }
            }
            "points" => {
                let ql: [f64; 4] = args[n..n + 4].try_into().unwrap();
                let legs = self.body.legs(&p, q, &ql);
                let mut i = 0;
                for leg in legs {
                    for pt in [leg.hip, leg.knee, leg.foot] {
                        out[i] = pt[0];
                        out[i + 1] = pt[1];
                        i += 2;
                    }
                }
            }
            "joint_torques" => {
                let ql: [f64; 4] = args[n..n + 4].try_into().unwrap();
                let f: [f64; 4] = args[n + 4..n + 8].try_into().unwrap();
                out.copy_from_slice(&self.body.joint_torques(&p, q, &ql, &f));
            }
            "torso" => out.copy_from_slice(&self.body.torso(&p, q, &args[n..2 * n])),
            "energy" => {
                let (t, v) = self.body.energy(&p, q, &args[n..2 * n]);
                out[0] = t;
                out[1] = v;
                out[2] = if self.body != Body::Rigid {
                    let (k, l) = (args[2 * n], args[2 * n + 1]);
                    0.5 * k * (l - q[3]).powi(2)
                } else {
                    0.0
                };
            }
            "spring_force" => out[0] = args[n] * (args[n + 1] - q[3]),
            _ => unreachable!(),
        }
    }
}

impl Model for RefModel {
    fn info(&self) -> &'static ModelInfo {
        self.info
    }

    fn eval(&self, function: usize, args: &[f64], params: &[f64], out: &mut [f64]) {
        self.value(function, args, params, out)
    }

    fn jacobian(&self, function: usize, args: &[f64], params: &[f64], values: &mut [f64]) {
        let f = &self.info.functions[function];
        let m = f.outputs.len();
        let mut a = args.to_vec();
        let (mut hi, mut lo) = (vec![0.0; m], vec![0.0; m]);
        for c in 0..f.n_args {
            let h = 1e-6 * (1.0 + args[c].abs());
            a[c] = args[c] + h;
            self.value(function, &a, params, &mut hi);
            a[c] = args[c] - h;
            self.value(function, &a, params, &mut lo);
            a[c] = args[c];
            for r in 0..m {
                values[r * f.n_args + c] = (hi[r] - lo[r]) / (2.0 * h);
            }
        }
    }

    fn hessian(
        &self,
        function: usize,
        args: &[f64],
        params: &[f64],
        weights: &[f64],
        values: &mut [f64],
    ) {
        let f = &self.info.functions[function];
        let mut out = vec![0.0; f.outputs.len()];
        let mut phi = |a: &[f64]| {
            self.value(function, a, params, &mut out);
            out.iter().zip(weights).map(|(o, w)| o * w).sum::<f64>()
        };
        let mut a = args.to_vec();
        for (slot, &(i, j)) in f.hessian.iter().enumerate() {
            let hi = 1e-4 * (1.0 + args[i].abs());
            let hj = 1e-4 * (1.0 + args[j].abs());
            let mut at = |si: f64, sj: f64| {
                a.copy_from_slice(args);
                a[i] += si * hi;
                a[j] += sj * hj;
                phi(&a)
            };
            values[slot] =
                (at(1.0, 1.0) - at(1.0, -1.0) - at(-1.0, 1.0) + at(-1.0, -1.0)) / (4.0 * hi * hj);
        }
    }

    fn mass_matrix(&self, q: &[f64], params: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.body.mass_matrix(&self.p(params), q));
    }

    fn bias(&self, q: &[f64], qd: &[f64], params: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.body.bias(&self.p(params), q, qd));
    }

    fn gravity(&self, q: &[f64], params: &[f64], out: &mut [f64]) {
        out.copy_from_slice(&self.body.gravity(&self.p(params), q));
    }
}
