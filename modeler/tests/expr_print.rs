//! Printing as plain math and LaTeX: exact expected strings, minimal parentheses, and
//! plain-form round trips through the parser.

use modeler::expr::{Arena, ExprError, ExprId};

fn build(a: &mut Arena, text: &str) -> ExprId {
    a.parse(text).unwrap()
}

#[test]
fn plain_and_latex_of_a_mass_matrix_entry() {
    let mut a = Arena::new();
    let e = build(&mut a, "I_b + m_f*l_s^2");
    assert_eq!(a.to_plain(e), "m_f*l_s^2 + I_b");
    assert_eq!(a.to_latex(e), "m_{f} l_{s}^{2} + I_{b}");
}

#[test]
fn plain_forms() {
    let mut a = Arena::new();
    let cases = [
        ("-m_f*sin(theta)*l_s", "-l_s*m_f*sin(theta)"),
        ("x - y", "x - y"),
        ("x - 1", "x - 1"),
        ("1/2*m*v^2", "m*v^2/2"),
        ("-(a + b)", "-a - b"),
        ("(a + b)*(c - d)", "(a + b)*(c - d)"),
        ("(a + b)^2", "(a + b)^2"),
        ("a/(b*c)", "a/(b*c)"),
        ("a/b^2", "a/b^2"),
        ("x^-1", "1/x"),
        ("3*x/(2*y)", "3*x/(2*y)"),
        ("x/2/(a + b)", "x/2/(a + b)"),
        ("x/(2*(a + b))", "x/(2*a + 2*b)"),
        ("3*(a + b)/(2*y)", "3*(a + b)/(2*y)"),
        ("sin(a + b)^2", "sin(a + b)^2"),
        ("sqrt(x^2 + 1)", "sqrt(x^2 + 1)"),
        ("cos(-t)", "cos(t)"),
        ("sin(-t)", "-sin(t)"),
        ("0.25*k", "k/4"),
        ("2.5e-1", "1/4"),
        ("-1/2", "-1/2"),
        ("x + x + 3*y - y", "2*x + 2*y"),
    ];
    for (input, want) in cases {
        let e = build(&mut a, input);
        assert_eq!(a.to_plain(e), want, "printing {input}");
    }
}

#[test]
fn latex_forms() {
    let mut a = Arena::new();
    let cases = [
        ("sin(theta)", "\\sin\\theta"),
        ("cos(q_1)", "\\cos q_{1}"),
        ("sin(theta)^2", "\\sin^{2}\\theta"),
        ("cos(theta + q1)", "\\cos\\left(q_{1} + \\theta\\right)"),
        ("m/2", "\\frac{m}{2}"),
        ("-k_s*l_s_rest", "-k_{s} l_{s,rest}"),
        ("sqrt(x)", "\\sqrt{x}"),
        ("theta_dot^2*m_f", "m_{f} \\dot{\\theta}^{2}"),
        ("l_s_dot", "\\dot{l}_{s}"),
        ("(a + b)^2", "\\left(a + b\\right)^{2}"),
        ("1/(x + y)", "\\frac{1}{x + y}"),
        ("tau*mass", "\\mathrm{mass} \\tau"),
    ];
    for (input, want) in cases {
        let e = build(&mut a, input);
        assert_eq!(a.to_latex(e), want, "latex of {input}");
    }
}

#[test]
fn printing_round_trips_through_the_parser() {
    let mut a = Arena::new();
    let inputs = [
        "m_f*l_s^2 + I_b - g*m_f*cos(theta)*l_s",
        "-m_f*theta_dot*(2*sin(theta)*l_s_dot + cos(theta)*l_s*theta_dot)",
        "a/(b + c)^3 - sqrt(2)*x/7 + 3/5",
        "sin(q1 - theta)^3*cos(2*q2)/(l*m)",
        "(x - 1)^-2 + x^-3*y",
    ];
    for input in inputs {
        let e = build(&mut a, input);
        let printed = a.to_plain(e);
        let back = a.parse(&printed).unwrap();
        assert_eq!(back, e, "{input} printed as {printed}");
        assert_eq!(a.to_plain(back), printed);
        // Deterministic across arenas: a fresh arena prints the same text.
        let mut b = Arena::new();
        let e2 = b.parse(&printed).unwrap();
        assert_eq!(b.to_plain(e2), printed);
        assert_eq!(b.to_latex(e2), a.to_latex(e));
    }
}

#[test]
fn parse_errors_name_the_column() {
    let mut a = Arena::new();
    let err = |a: &mut Arena, s: &str| match a.parse(s) {
        Err(ExprError::Parse { column, message }) => (column, message),
        other => panic!("expected a parse error for {s:?}, got {other:?}"),
    };
    let (col, msg) = err(&mut a, "a + * b");
    assert_eq!(col, 5);
    assert!(msg.contains("expected a number, a name or `(`"), "{msg}");
    let (col, _) = err(&mut a, "sin(x");
    assert_eq!(col, 6);
    let (col, msg) = err(&mut a, "tan(x)");
    assert_eq!(col, 1);
    assert!(msg.contains("unknown function `tan`"), "{msg}");
    let (col, msg) = err(&mut a, "x^y");
    assert_eq!(col, 3);
    assert!(msg.contains("integer exponent"), "{msg}");
    let (col, _) = err(&mut a, "x y");
    assert_eq!(col, 3);
    let (col, _) = err(&mut a, "");
    assert_eq!(col, 1);
    // Division by a zero constant parses but is recorded.
    let mut b = Arena::new();
    b.parse("1/(2 - 2)").unwrap();
    assert_eq!(b.check(), Err(ExprError::DivisionByZero));
}
