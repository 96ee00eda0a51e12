//! Quasi-polynomials with named parameters: coefficients and delays as arithmetic
//! expressions (`"K*eta"`, `"2 + 1/omega_bar"`), for charts and critical values over them.
//!
//! Grammar (usual precedence, `^` right-associative, unary minus):
//!
//! ```text
//! expr    = product (('+' | '-') product)*
//! product = power (('*' | '/') power)*
//! power   = unary ('^' power)?
//! unary   = '-' unary | atom
//! atom    = number | name | name '(' expr ')' | '(' expr ')'
//! ```
//!
//! Functions: `exp`, `ln`, `sqrt`, `sin`, `cos`, `abs`; the constant `pi`. Names are
//! `[A-Za-z_][A-Za-z0-9_]*` and must be parameters of the template.

use super::{QuasiPolynomial, Term};
use crate::error::{Error, Result};

/// A parsed arithmetic expression.
#[derive(Debug, Clone, PartialEq)]
pub enum Expr {
    /// A number.
    Num(f64),
    /// A parameter.
    Var(String),
    /// −e.
    Neg(Box<Expr>),
    /// A binary operation: one of `+ - * / ^`.
    Bin(char, Box<Expr>, Box<Expr>),
    /// A function of one argument.
    Call(String, Box<Expr>),
}

const FUNCTIONS: [&str; 6] = ["exp", "ln", "sqrt", "sin", "cos", "abs"];

impl Expr {
    /// Parse `text`; the error names `what` (e.g. `term 2: poly[0]`) and the position.
    pub fn parse(text: &str, what: &str) -> Result<Expr> {
        let chars: Vec<char> = text.chars().collect();
        let mut p = Parser {
            s: &chars,
            i: 0,
            what,
            text,
        };
        let e = p.expr()?;
        p.ws();
        if p.i < chars.len() {
            return Err(p.err("unexpected character"));
        }
        Ok(e)
    }

    /// The value with `lookup` giving each parameter (`None`: unknown name).
    pub fn eval(&self, lookup: &dyn Fn(&str) -> Option<f64>) -> std::result::Result<f64, String> {
        Ok(match self {
            Expr::Num(x) => *x,
            Expr::Var(n) => lookup(n).ok_or_else(|| format!("unknown parameter `{n}`"))?,
            Expr::Neg(e) => -e.eval(lookup)?,
            Expr::Bin(op, a, b) => {
                let (a, b) = (a.eval(lookup)?, b.eval(lookup)?);
                match op {
                    '+' => a + b,
                    '-' => a - b,
                    '*' => a * b,
                    '/' => a / b,
                    _ => a.powf(b),
                }
            }
            Expr::Call(f, e) => {
                let x = e.eval(lookup)?;
                match f.as_str() {
                    "exp" => x.exp(),
                    "ln" => x.ln(),
                    "sqrt" => x.sqrt(),
                    "sin" => x.sin(),
                    "cos" => x.cos(),
                    _ => x.abs(),
                }
            }
        })
    }

    /// Every parameter name used.
    pub fn names(&self, out: &mut Vec<String>) {
        match self {
            Expr::Num(_) => {}
            Expr::Var(n) => out.push(n.clone()),
            Expr::Neg(e) | Expr::Call(_, e) => e.names(out),
            Expr::Bin(_, a, b) => {
                a.names(out);
                b.names(out);
            }
        }
    }
}

struct Parser<'a> {
    s: &'a [char],
    i: usize,
    what: &'a str,
    text: &'a str,
}

impl Parser<'_> {
    fn err(&self, msg: &str) -> Error {
        Error::InvalidQuasiPolynomial(format!(
            "{}: {msg} at position {} of \"{}\"",
            self.what,
            self.i + 1,
            self.text
        ))
    }
    fn ws(&mut self) {
        while self.i < self.s.len() && self.s[self.i].is_whitespace() {
            self.i += 1;
        }
    }
    fn peek(&mut self) -> Option<char> {
        self.ws();
        self.s.get(self.i).copied()
    }
    fn expr(&mut self) -> Result<Expr> {
        let mut e = self.product()?;
        while let Some(op @ ('+' | '-')) = self.peek() {
            self.i += 1;
            e = Expr::Bin(op, Box::new(e), Box::new(self.product()?));
        }
        Ok(e)
    }
    fn product(&mut self) -> Result<Expr> {
        let mut e = self.power()?;
        while let Some(op @ ('*' | '/')) = self.peek() {
            self.i += 1;
            e = Expr::Bin(op, Box::new(e), Box::new(self.power()?));
        }
        Ok(e)
    }
    fn power(&mut self) -> Result<Expr> {
        let base = self.unary()?;
        if self.peek() == Some('^') {
            self.i += 1;
            return Ok(Expr::Bin('^', Box::new(base), Box::new(self.power()?)));
        }
        Ok(base)
    }
    fn unary(&mut self) -> Result<Expr> {
        if self.peek() == Some('-') {
            self.i += 1;
            return Ok(Expr::Neg(Box::new(self.unary()?)));
        }
        if self.peek() == Some('+') {
            self.i += 1;
            return self.unary();
        }
        self.atom()
    }
    fn atom(&mut self) -> Result<Expr> {
        match self.peek() {
            Some('(') => {
                self.i += 1;
                let e = self.expr()?;
                if self.peek() != Some(')') {
                    return Err(self.err("expected `)`"));
                }
                self.i += 1;
                Ok(e)
            }
            Some(c) if c.is_ascii_digit() || c == '.' => {
                let start = self.i;
                while self.i < self.s.len()
                    && (self.s[self.i].is_ascii_digit()
                        || self.s[self.i] == '.'
                        || ((self.s[self.i] == 'e' || self.s[self.i] == 'E')
                            && self.i + 1 < self.s.len())
                        || ((self.s[self.i] == '-' || self.s[self.i] == '+')
                            && matches!(self.s[self.i - 1], 'e' | 'E')))
                {
                    self.i += 1;
                }
                let t: String = self.s[start..self.i].iter().collect();
                t.parse::<f64>().map(Expr::Num).map_err(|_| {
                    self.i = start;
                    self.err("not a number")
                })
            }
            Some(c) if c.is_ascii_alphabetic() || c == '_' => {
                let start = self.i;
                while self.i < self.s.len()
                    && (self.s[self.i].is_ascii_alphanumeric() || self.s[self.i] == '_')
                {
                    self.i += 1;
                }
                let name: String = self.s[start..self.i].iter().collect();
                if self.peek() == Some('(') {
                    if !FUNCTIONS.contains(&name.as_str()) {
                        self.i = start;
                        return Err(self.err(&format!(
                            "unknown function `{name}` (known: {})",
                            FUNCTIONS.join(", ")
                        )));
                    }
                    self.i += 1;
                    let e = self.expr()?;
                    if self.peek() != Some(')') {
                        return Err(self.err("expected `)`"));
                    }
                    self.i += 1;
                    return Ok(Expr::Call(name, Box::new(e)));
                }
                if name == "pi" {
                    return Ok(Expr::Num(std::f64::consts::PI));
                }
                Ok(Expr::Var(name))
            }
            _ => Err(self.err("expected a number, a name or `(`")),
        }
    }
}

/// One term with expressions for its coefficients and delay.
#[derive(Debug, Clone, PartialEq)]
pub struct TermTemplate {
    /// Coefficients of pₖ in ascending powers of λ.
    pub poly: Vec<Expr>,
    /// The delay τₖ.
    pub delay: Expr,
}

/// A quasi-polynomial whose coefficients and delays depend on named parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct QuasiTemplate {
    /// The terms.
    pub terms: Vec<TermTemplate>,
    /// The parameters and their values (in the order given).
    pub parameters: Vec<(String, f64)>,
    /// Whether λ = 0 is a root for every parameter value, to be deflated.
    pub deflate_zero: bool,
}

impl QuasiTemplate {
    /// Check that every name used is a parameter, and every value finite.
    pub fn new(
        terms: Vec<TermTemplate>,
        parameters: Vec<(String, f64)>,
        deflate_zero: bool,
    ) -> Result<Self> {
        for (n, v) in &parameters {
            if !v.is_finite() {
                return Err(Error::invalid(&format!("parameters.{n}"), *v, "finite"));
            }
        }
        for (k, t) in terms.iter().enumerate() {
            let mut names = Vec::new();
            t.delay.names(&mut names);
            for c in &t.poly {
                c.names(&mut names);
            }
            if let Some(n) = names
                .iter()
                .find(|n| !parameters.iter().any(|(p, _)| p == *n))
            {
                return Err(Error::InvalidQuasiPolynomial(format!(
                    "term {}: unknown parameter `{n}` (declare it under [parameters])",
                    k + 1
                )));
            }
        }
        Ok(Self {
            terms,
            parameters,
            deflate_zero,
        })
    }

    /// The value of a parameter.
    pub fn parameter(&self, name: &str) -> Option<f64> {
        self.parameters
            .iter()
            .find(|(n, _)| n == name)
            .map(|(_, v)| *v)
    }

    /// The same template with `name` set to `value` (an unknown name is an error).
    pub fn with(&self, name: &str, value: f64) -> Result<Self> {
        let mut t = self.clone();
        match t.parameters.iter_mut().find(|(n, _)| n == name) {
            Some(p) => p.1 = value,
            None => {
                let known: Vec<&str> = self.parameters.iter().map(|(n, _)| n.as_str()).collect();
                return Err(Error::InvalidQuasiPolynomial(format!(
                    "unknown parameter `{name}` (the file declares: {})",
                    known.join(", ")
                )));
            }
        }
        Ok(t)
    }

    /// The quasi-polynomial at the current values; an expression that is not finite is an
    /// error naming its term and field.
    pub fn instantiate(&self) -> Result<QuasiPolynomial> {
        let lookup = |n: &str| self.parameter(n);
        let value = |e: &Expr, what: String| -> Result<f64> {
            let v = e
                .eval(&lookup)
                .map_err(|m| Error::InvalidQuasiPolynomial(format!("{what}: {m}")))?;
            if v.is_finite() {
                Ok(v)
            } else {
                Err(Error::invalid(&what, v, "finite at the parameter values"))
            }
        };
        let mut terms = Vec::with_capacity(self.terms.len());
        for (k, t) in self.terms.iter().enumerate() {
            let poly = t
                .poly
                .iter()
                .enumerate()
                .map(|(j, c)| value(c, format!("term {}: poly[{j}]", k + 1)))
                .collect::<Result<Vec<f64>>>()?;
            terms.push(Term {
                poly,
                delay: value(&t.delay, format!("term {}: delay", k + 1))?,
            });
        }
        QuasiPolynomial::new(&terms, self.deflate_zero)
    }
}
