//! Arithmetic expressions in OpenSim's syntax (its Lepton parser), as
//! `ExpressionBasedCoordinateForce`, `ExpressionBasedBushingForce` and
//! `ExpressionBasedPointToPointForce` carry them, e.g.
//!
//! ```text
//! -10*q - 0.5*qdot + step(q - 0.2)*(-100*(q - 0.2)^2)
//! ```
//!
//! Grammar (Lepton's, `Vendors/lepton/src/Parser.cpp` in OpenSim 4.6):
//!
//! * numbers `12`, `1.5`, `.5`, `2e-3`; variables are any other run of
//!   characters up to an operator, comma, parenthesis or blank;
//! * binary operators `+ -` (precedence 0), `* /` (1), `^` (3, right
//!   associative; the others are left associative); unary minus binds at
//!   precedence 2, so `-x^2 = −(x²)` and `-a*b = (−a)·b`;
//! * functions, their name immediately followed by `(`: `sqrt exp log sin
//!   cos sec csc tan cot asin acos atan sinh cosh tanh erf erfc step delta
//!   square cube recip abs` of one argument and `min max` of two;
//!   `step(x) = 1` for `x ≥ 0` else 0, `delta(x) = 1` for `x = 0` else 0;
//! * subexpressions after semicolons: `a*x; a = 2 + b; b = 3` (each may use
//!   those defined after it).
//!
//! Variables must be among the names the caller allows (`q`, `qdot` for a
//! coordinate force); anything else is an error naming the position.

use std::fmt;

/// A parse failure: what was wrong and where (0-based byte offset).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("expression '{expression}': {msg} (at character {position})")]
pub struct ExpressionError {
    pub expression: String,
    pub position: usize,
    pub msg: String,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Fun {
    Sqrt,
    Exp,
    Log,
    Sin,
    Cos,
    Sec,
    Csc,
    Tan,
    Cot,
    Asin,
    Acos,
    Atan,
    Sinh,
    Cosh,
    Tanh,
    Erf,
    Erfc,
    Step,
    Delta,
    Square,
    Cube,
    Recip,
    Abs,
    Min,
    Max,
}

impl Fun {
    fn of(name: &str) -> Option<Fun> {
        use Fun::*;
        Some(match name {
            "sqrt" => Sqrt,
            "exp" => Exp,
            "log" => Log,
            "sin" => Sin,
            "cos" => Cos,
            "sec" => Sec,
            "csc" => Csc,
            "tan" => Tan,
            "cot" => Cot,
            "asin" => Asin,
            "acos" => Acos,
            "atan" => Atan,
            "sinh" => Sinh,
            "cosh" => Cosh,
            "tanh" => Tanh,
            "erf" => Erf,
            "erfc" => Erfc,
            "step" => Step,
            "delta" => Delta,
            "square" => Square,
            "cube" => Cube,
            "recip" => Recip,
            "abs" => Abs,
            "min" => Min,
            "max" => Max,
            _ => return None,
        })
    }

    fn arity(self) -> usize {
        if matches!(self, Fun::Min | Fun::Max) { 2 } else { 1 }
    }

    fn apply(self, a: f64, b: f64) -> f64 {
        use Fun::*;
        match self {
            Sqrt => a.sqrt(),
            Exp => a.exp(),
            Log => a.ln(),
            Sin => a.sin(),
            Cos => a.cos(),
            Sec => 1.0 / a.cos(),
            Csc => 1.0 / a.sin(),
            Tan => a.tan(),
            Cot => 1.0 / a.tan(),
            Asin => a.asin(),
            Acos => a.acos(),
            Atan => a.atan(),
            Sinh => a.sinh(),
            Cosh => a.cosh(),
            Tanh => a.tanh(),
            Erf => erf(a),
            Erfc => 1.0 - erf(a),
            Step => {
                if a >= 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Delta => {
                if a == 0.0 {
                    1.0
                } else {
                    0.0
                }
            }
            Square => a * a,
            Cube => a * a * a,
            Recip => 1.0 / a,
            Abs => a.abs(),
            Min => a.min(b),
            Max => a.max(b),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Node {
    Const(f64),
    Var(usize),
    Neg(Box<Node>),
    Bin(char, Box<Node>, Box<Node>),
    Call(Fun, Vec<Node>),
}

impl Node {
    fn eval(&self, v: &[f64]) -> f64 {
        match self {
            Node::Const(c) => *c,
            Node::Var(i) => v[*i],
            Node::Neg(a) => -a.eval(v),
            Node::Bin(op, a, b) => {
                let (x, y) = (a.eval(v), b.eval(v));
                match op {
                    '+' => x + y,
                    '-' => x - y,
                    '*' => x * y,
                    '/' => x / y,
                    _ => x.powf(y),
                }
            }
            Node::Call(f, args) => {
                let a = args[0].eval(v);
                let b = args.get(1).map_or(0.0, |n| n.eval(v));
                f.apply(a, b)
            }
        }
    }
}

/// A parsed expression over a fixed list of variables.
#[derive(Debug, Clone, PartialEq)]
pub struct Expression {
    text: String,
    variables: Vec<String>,
    root: Node,
}

impl fmt::Display for Expression {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.text)
    }
}

#[derive(Debug, Clone, PartialEq)]
enum Tok {
    Num(f64),
    Name(String),
    Fun(String),
    Op(char),
    LParen,
    RParen,
    Comma,
}

const OPERATORS: &str = "+-*/^";

fn tokenize(s: &str, base: usize, full: &str) -> Result<Vec<(Tok, usize)>, ExpressionError> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let c = b[i] as char;
        let at = base + i;
        if c.is_ascii_whitespace() {
            i += 1;
            continue;
        }
        if c == '(' {
            out.push((Tok::LParen, at));
            i += 1;
        } else if c == ')' {
            out.push((Tok::RParen, at));
            i += 1;
        } else if c == ',' {
            out.push((Tok::Comma, at));
            i += 1;
        } else if OPERATORS.contains(c) {
            out.push((Tok::Op(c), at));
            i += 1;
        } else if c == '.' || c.is_ascii_digit() {
            let start = i;
            let mut dot = c == '.';
            let mut exp = false;
            i += 1;
            while i < b.len() {
                let d = b[i] as char;
                if d.is_ascii_digit() {
                    i += 1;
                } else if d == '.' && !dot {
                    dot = true;
                    i += 1;
                } else if (d == 'e' || d == 'E') && !exp {
                    exp = true;
                    if i + 1 < b.len() && (b[i + 1] == b'-' || b[i + 1] == b'+') {
                        i += 1;
                    }
                    i += 1;
                } else {
                    break;
                }
            }
            let t = &s[start..i];
            let v: f64 = t.parse().map_err(|_| ExpressionError { expression: full.into(), position: at, msg: format!("'{t}' is not a number") })?;
            out.push((Tok::Num(v), at));
        } else {
            let start = i;
            while i < b.len() {
                let d = b[i] as char;
                if d == '(' {
                    break;
                }
                if OPERATORS.contains(d) || d == ',' || d == ')' || d.is_ascii_whitespace() {
                    break;
                }
                i += 1;
            }
            let name = s[start..i].to_string();
            if i < b.len() && b[i] == b'(' {
                i += 1;
                out.push((Tok::Fun(name), at));
            } else {
                out.push((Tok::Name(name), at));
            }
        }
    }
    Ok(out)
}

struct Parser<'a> {
    toks: Vec<(Tok, usize)>,
    pos: usize,
    full: &'a str,
    end: usize,
    variables: &'a [String],
    subs: &'a [(String, Node)],
}

impl Parser<'_> {
    fn err(&self, at: usize, msg: impl Into<String>) -> ExpressionError {
        ExpressionError { expression: self.full.into(), position: at, msg: msg.into() }
    }

    fn here(&self) -> usize {
        self.toks.get(self.pos).map_or(self.end, |t| t.1)
    }

    fn precedence(&mut self, min: u8) -> Result<Node, ExpressionError> {
        let Some((tok, at)) = self.toks.get(self.pos).cloned() else {
            return Err(self.err(self.end, "unexpected end of expression"));
        };
        self.pos += 1;
        let mut result = match tok {
            Tok::Num(v) => Node::Const(v),
            Tok::Name(n) => {
                if let Some((_, node)) = self.subs.iter().find(|(s, _)| *s == n) {
                    node.clone()
                } else if let Some(i) = self.variables.iter().position(|v| *v == n) {
                    Node::Var(i)
                } else {
                    return Err(self.err(at, format!("unknown variable '{n}' (allowed: {})", self.variables.join(", "))));
                }
            }
            Tok::LParen => {
                let inner = self.precedence(0)?;
                match self.toks.get(self.pos) {
                    Some((Tok::RParen, _)) => self.pos += 1,
                    _ => return Err(self.err(self.here(), "unbalanced parentheses")),
                }
                inner
            }
            Tok::Fun(name) => {
                let f = Fun::of(&name).ok_or_else(|| self.err(at, format!("unknown function '{name}'")))?;
                let mut args = vec![self.precedence(0)?];
                while let Some((Tok::Comma, _)) = self.toks.get(self.pos) {
                    self.pos += 1;
                    args.push(self.precedence(0)?);
                }
                match self.toks.get(self.pos) {
                    Some((Tok::RParen, _)) => self.pos += 1,
                    _ => return Err(self.err(self.here(), "unbalanced parentheses")),
                }
                if args.len() != f.arity() {
                    return Err(self.err(at, format!("function '{name}' takes {} argument(s), found {}", f.arity(), args.len())));
                }
                Node::Call(f, args)
            }
            Tok::Op('-') => Node::Neg(Box::new(self.precedence(2)?)),
            other => return Err(self.err(at, format!("unexpected {}", describe(&other)))),
        };
        while let Some((Tok::Op(op), _)) = self.toks.get(self.pos).cloned() {
            let (prec, left) = match op {
                '+' | '-' => (0, true),
                '*' | '/' => (1, true),
                _ => (3, false),
            };
            if prec < min {
                return Ok(result);
            }
            self.pos += 1;
            let rhs = self.precedence(if left { prec + 1 } else { prec })?;
            result = Node::Bin(op, Box::new(result), Box::new(rhs));
        }
        Ok(result)
    }
}

fn describe(t: &Tok) -> String {
    match t {
        Tok::Num(v) => format!("number {v}"),
        Tok::Name(n) => format!("'{n}'"),
        Tok::Fun(n) => format!("'{n}('"),
        Tok::Op(c) => format!("'{c}'"),
        Tok::LParen => "'('".into(),
        Tok::RParen => "')'".into(),
        Tok::Comma => "','".into(),
    }
}

impl Expression {
    /// Parse `text` with the given variable names.
    pub fn parse(text: &str, variables: &[&str]) -> Result<Self, ExpressionError> {
        let vars: Vec<String> = variables.iter().map(|s| s.to_string()).collect();
        // Split off `; name = value` subexpressions (last first, as Lepton).
        let mut parts: Vec<(usize, &str)> = Vec::new();
        let mut start = 0;
        for (i, c) in text.char_indices() {
            if c == ';' {
                parts.push((start, &text[start..i]));
                start = i + 1;
            }
        }
        parts.push((start, &text[start..]));
        let (main_at, main) = parts[0];
        let mut subs: Vec<(String, Node)> = Vec::new();
        for &(at, sub) in parts[1..].iter().rev() {
            if sub.trim().is_empty() {
                continue;
            }
            let eq = sub.find('=').ok_or_else(|| ExpressionError {
                expression: text.into(),
                position: at,
                msg: "subexpression does not specify a name (expected 'name = value')".into(),
            })?;
            let name = sub[..eq].trim().to_string();
            if name.is_empty() {
                return Err(ExpressionError { expression: text.into(), position: at, msg: "subexpression does not specify a name".into() });
            }
            let node = Self::parse_part(&sub[eq + 1..], at + eq + 1, text, &vars, &subs)?;
            subs.retain(|(n, _)| *n != name);
            subs.push((name, node));
        }
        let root = Self::parse_part(main, main_at, text, &vars, &subs)?;
        Ok(Self { text: text.trim().to_string(), variables: vars, root })
    }

    fn parse_part(s: &str, base: usize, full: &str, vars: &[String], subs: &[(String, Node)]) -> Result<Node, ExpressionError> {
        let toks = tokenize(s, base, full)?;
        let mut p = Parser { toks, pos: 0, full, end: base + s.len(), variables: vars, subs };
        let node = p.precedence(0)?;
        if let Some((t, at)) = p.toks.get(p.pos) {
            return Err(p.err(*at, format!("unexpected {} after the end of the expression", describe(t))));
        }
        Ok(node)
    }

    /// Value at `values` (one per variable, in the order given to
    /// [`Expression::parse`]).
    pub fn eval(&self, values: &[f64]) -> f64 {
        self.root.eval(values)
    }

    /// The variable names, in evaluation order.
    pub fn variables(&self) -> &[String] {
        &self.variables
    }

    /// Does the expression read variable `name`?
    pub fn uses(&self, name: &str) -> bool {
        fn walk(n: &Node, i: usize) -> bool {
            match n {
                Node::Var(k) => *k == i,
                Node::Const(_) => false,
                Node::Neg(a) => walk(a, i),
                Node::Bin(_, a, b) => walk(a, i) || walk(b, i),
                Node::Call(_, args) => args.iter().any(|a| walk(a, i)),
            }
        }
        self.variables.iter().position(|v| v == name).is_some_and(|i| walk(&self.root, i))
    }
}

/// The error function, to about 1e-16 relative: Abramowitz & Stegun 7.1.26
/// is too coarse, so use the series for |x| < 2.5 and the continued
/// fraction of erfc beyond (Numerical Recipes, 3rd ed., §6.2).
pub fn erf(x: f64) -> f64 {
    if x.is_nan() {
        return x;
    }
    let ax = x.abs();
    let v = if ax < 2.5 {
        // erf x = 2/√π Σ (−1)ⁿ x^(2n+1) / (n! (2n+1))
        let mut sum = 0.0;
        let mut term = ax;
        let x2 = ax * ax;
        let mut n = 0.0;
        loop {
            let t = term / (2.0 * n + 1.0);
            sum += t;
            if t.abs() < 1e-17 * sum.abs() {
                break;
            }
            n += 1.0;
            term *= -x2 / n;
        }
        sum * std::f64::consts::FRAC_2_SQRT_PI
    } else if ax > 6.0 {
        1.0
    } else {
        // erfc x = e^(−x²)/√π · 1/(x + 1/2/(x + 1/(x + 3/2/(x + …))))
        let mut f = ax;
        for k in (1..60).rev() {
            f = ax + (k as f64 / 2.0) / f;
        }
        1.0 - (-ax * ax).exp() / (std::f64::consts::PI.sqrt() * f)
    };
    if x < 0.0 { -v } else { v }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, vars: &[&str], vals: &[f64]) -> f64 {
        Expression::parse(s, vars).unwrap_or_else(|e| panic!("{e}")).eval(vals)
    }

    #[test]
    fn precedence_and_associativity_follow_lepton() {
        assert_eq!(ev("1+2*3", &[], &[]), 7.0);
        assert_eq!(ev("(1+2)*3", &[], &[]), 9.0);
        assert_eq!(ev("2^3^2", &[], &[]), 512.0); // right associative
        assert_eq!(ev("-2^2", &[], &[]), -4.0); // unary minus below ^
        assert_eq!(ev("-2*3", &[], &[]), -6.0);
        assert_eq!(ev("8/2/2", &[], &[]), 2.0); // left associative
        assert_eq!(ev("10-3-2", &[], &[]), 5.0);
        assert_eq!(ev("2^-1", &[], &[]), 0.5);
        assert_eq!(ev("- -3", &[], &[]), 3.0);
        assert_eq!(ev(" 1.5e2 + .5 + 2E-1 ", &[], &[]), 150.7);
    }

    #[test]
    fn functions_and_variables() {
        let vars = ["q", "qdot"];
        let (q, qd) = (0.3f64, -1.2f64);
        let v = ev("-10*q - 0.5*qdot + step(q-0.2)*(-100*(q-0.2)^2)", &vars, &[q, qd]);
        assert!((v - (-10.0 * q - 0.5 * qd - 100.0 * (q - 0.2f64).powi(2))).abs() < 1e-15);
        assert_eq!(ev("step(q)", &vars, &[0.0, 0.0]), 1.0);
        assert_eq!(ev("delta(q)+delta(qdot-1)", &vars, &[0.0, 0.0]), 1.0);
        assert_eq!(ev("min(q, qdot) + max(q,qdot)", &vars, &[q, qd]), q + qd);
        assert!((ev("sec(q)*cos(q) + csc(q)*sin(q) + cot(q)*tan(q)", &vars, &[q, qd]) - 3.0).abs() < 1e-15);
        assert_eq!(ev("square(q)+cube(q)+recip(q)+abs(qdot)", &vars, &[2.0, -3.0]), 4.0 + 8.0 + 0.5 + 3.0);
        assert!((ev("sqrt(exp(log(4)))", &[], &[]) - 2.0).abs() < 1e-15);
        assert!(
            (ev("sinh(q)-cosh(q)+tanh(q)+asin(q)+acos(q)+atan(q)", &vars, &[q, 0.0]) - (q.sinh() - q.cosh() + q.tanh() + q.asin() + q.acos() + q.atan())).abs()
                < 1e-15
        );
        assert!(Expression::parse("q*qdot", &vars).unwrap().uses("qdot"));
        assert!(!Expression::parse("q*2", &vars).unwrap().uses("qdot"));
    }

    #[test]
    fn subexpressions() {
        assert_eq!(ev("a*q; a = 2 + b; b = 3", &["q"], &[2.0]), 10.0);
    }

    /// erf against tabulated values (Abramowitz & Stegun Table 7.1, 15 digits).
    #[test]
    fn erf_matches_tables() {
        for (x, e) in [(0.1, 0.112462916018285), (0.5, 0.520499877813047), (1.0, 0.842700792949715), (2.0, 0.995322265018953), (3.0, 0.999977909503001)] {
            assert!((erf(x) - e).abs() < 1e-14, "erf({x}) = {} vs {e}", erf(x));
            assert!((erf(-x) + e).abs() < 1e-14);
        }
    }

    #[test]
    fn errors_name_the_place() {
        let e = Expression::parse("q + z", &["q"]).unwrap_err();
        assert_eq!(e.position, 4);
        assert!(e.msg.contains("unknown variable 'z'"), "{e}");
        let e = Expression::parse("foo(q)", &["q"]).unwrap_err();
        assert!(e.msg.contains("unknown function 'foo'"), "{e}");
        assert!(Expression::parse("(q + 1", &["q"]).unwrap_err().msg.contains("unbalanced"));
        assert!(Expression::parse("q +", &["q"]).unwrap_err().msg.contains("end of expression"));
        assert!(Expression::parse("q q", &["q"]).unwrap_err().msg.contains("after the end"));
        assert!(Expression::parse("sin (q)", &["q"]).is_err()); // Lepton: a function name must touch its '('
        assert!(Expression::parse("max(q)", &["q"]).unwrap_err().msg.contains("2 argument"));
        assert!(Expression::parse("", &["q"]).is_err());
    }
}
