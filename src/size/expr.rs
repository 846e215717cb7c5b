//! Size and load expressions (`min(10, 0.5 + 0.2*sqrt((x-40)^2 + (y-40)^2))`), parsed once and
//! compiled to a flat stack program, since a size field is evaluated millions of times.
//!
//! Written by hand rather than taken from a crate: the grammar is the contract's (with `^` right
//! associative, `ln`, variadic `min`/`max`), the variables are fixed (x, y, z) and evaluation
//! must not allocate; the general evaluators on crates.io look variables up by name per call.

use std::fmt;

/// A compiled expression in x, y and z.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    ops: Vec<Op>,
    depth: usize,
    source: String,
}

/// Why an expression did not parse: the message and the byte offset where it went wrong.
#[derive(Clone, Debug, PartialEq)]
pub struct ExprError {
    /// What is wrong.
    pub message: String,
    /// Byte offset into the source.
    pub offset: usize,
}

impl fmt::Display for ExprError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} at character {}", self.message, self.offset + 1)
    }
}

impl std::error::Error for ExprError {}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Func {
    Sqrt,
    Abs,
    Exp,
    Ln,
    Sin,
    Cos,
    Tan,
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Op {
    Const(f64),
    Var(u8),
    Add,
    Sub,
    Mul,
    Div,
    Pow,
    /// `a^2`, as a * a: the rounded square itself, where the library's pow may be an ulp off,
    /// and a fiftieth of its cost (size fields are full of squared distances).
    Square,
    Neg,
    Call(Func),
    Min(u8),
    Max(u8),
}

/// Deepest stack a program may need; deeper nesting is refused at parse time.
const MAX_DEPTH: usize = 64;

/// Deepest nesting the parser follows (it recurses once per level): 200,000 brackets had
/// overflowed the thread's stack, where this many take a few hundred kilobytes.
const MAX_NESTING: usize = 256;

/// Most size expressions need no deeper stack than this.
const SHALLOW: usize = 8;

impl Expr {
    /// Parses and compiles `source`.
    pub fn parse(source: &str) -> Result<Expr, ExprError> {
        let mut p = Parser {
            s: source.as_bytes(),
            pos: 0,
            ops: Vec::new(),
            nesting: 0,
        };
        p.expr()?;
        p.skip_ws();
        if p.pos < p.s.len() {
            return Err(p.err(format!("unexpected '{}'", p.s[p.pos] as char)));
        }
        let ops = fold_constants(p.ops);
        let depth = stack_depth(&ops);
        if depth > MAX_DEPTH {
            return Err(ExprError {
                message: "expression nested too deeply".into(),
                offset: 0,
            });
        }
        Ok(Expr {
            ops,
            depth,
            source: source.to_string(),
        })
    }

    /// The source text.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// The value when the expression uses no variable.
    pub fn constant(&self) -> Option<f64> {
        match self.ops.as_slice() {
            [Op::Const(c)] => Some(*c),
            _ => None,
        }
    }

    /// True when the expression reads the variable `name` (x, y or z).
    pub fn uses(&self, name: char) -> bool {
        let k = match name {
            'x' => 0,
            'y' => 1,
            'z' => 2,
            _ => return false,
        };
        self.ops.contains(&Op::Var(k))
    }

    /// Evaluates at the point (x, y, z); a 2D point passes z = 0.
    #[inline]
    pub fn eval(&self, p: [f64; 3]) -> f64 {
        // a stack as deep as the program needs: clearing all 64 slots on every call had been
        // a tenth of a graded field's look-up
        if self.depth <= SHALLOW {
            self.run::<SHALLOW>(p)
        } else {
            self.run::<MAX_DEPTH>(p)
        }
    }

    /// The program run on a stack of N slots (N at least its depth).
    #[inline]
    fn run<const N: usize>(&self, p: [f64; 3]) -> f64 {
        let mut st = [0.0f64; N];
        let mut n = 0usize;
        for op in &self.ops {
            match *op {
                Op::Const(c) => {
                    st[n] = c;
                    n += 1;
                }
                Op::Var(k) => {
                    st[n] = p[k as usize];
                    n += 1;
                }
                Op::Neg => st[n - 1] = -st[n - 1],
                Op::Square => st[n - 1] *= st[n - 1],
                Op::Call(f) => st[n - 1] = apply(f, st[n - 1]),
                Op::Min(k) | Op::Max(k) => {
                    let k = k as usize;
                    let is_min = matches!(op, Op::Min(_));
                    let mut v = st[n - k];
                    for &w in &st[n - k + 1..n] {
                        v = if is_min { min_nan(v, w) } else { max_nan(v, w) };
                    }
                    n -= k - 1;
                    st[n - 1] = v;
                }
                bin => {
                    let b = st[n - 1];
                    n -= 1;
                    let a = st[n - 1];
                    st[n - 1] = match bin {
                        Op::Add => a + b,
                        Op::Sub => a - b,
                        Op::Mul => a * b,
                        Op::Div => a / b,
                        _ => a.powf(b),
                    };
                }
            }
        }
        debug_assert_eq!(n, 1);
        st[0]
    }

    /// Evaluates at a point of dimension 1 to 3 (missing coordinates are 0).
    #[inline]
    pub fn eval_at(&self, p: &[f64]) -> f64 {
        let mut q = [0.0; 3];
        q[..p.len()].copy_from_slice(p);
        self.eval(q)
    }
}

// min and max propagate NaN so that a bad size is reported, not silently dropped.
fn min_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.min(b)
    }
}

fn max_nan(a: f64, b: f64) -> f64 {
    if a.is_nan() || b.is_nan() {
        f64::NAN
    } else {
        a.max(b)
    }
}

fn apply(f: Func, v: f64) -> f64 {
    match f {
        Func::Sqrt => v.sqrt(),
        Func::Abs => v.abs(),
        Func::Exp => v.exp(),
        Func::Ln => v.ln(),
        Func::Sin => v.sin(),
        Func::Cos => v.cos(),
        Func::Tan => v.tan(),
    }
}

fn stack_depth(ops: &[Op]) -> usize {
    let (mut n, mut max) = (0isize, 0isize);
    for op in ops {
        n += match op {
            Op::Const(_) | Op::Var(_) => 1,
            Op::Neg | Op::Square | Op::Call(_) => 0,
            Op::Min(k) | Op::Max(k) => 1 - *k as isize,
            _ => -1,
        };
        max = max.max(n);
    }
    max as usize
}

/// Replaces every operation whose operands are all constants by its value, and a square of a
/// variable operand by [`Op::Square`].
fn fold_constants(ops: Vec<Op>) -> Vec<Op> {
    let mut out: Vec<Op> = Vec::with_capacity(ops.len());
    for op in ops {
        let arity = match op {
            Op::Const(_) | Op::Var(_) => 0,
            Op::Neg | Op::Square | Op::Call(_) => 1,
            Op::Min(k) | Op::Max(k) => k as usize,
            _ => 2,
        };
        // a constant base is folded below, by pow, as any constant operation is
        let squares_a_variable = op == Op::Pow
            && out.last() == Some(&Op::Const(2.0))
            && out.len() >= 2
            && !matches!(out[out.len() - 2], Op::Const(_));
        if squares_a_variable {
            out.pop();
            out.push(Op::Square);
            continue;
        }
        out.push(op);
        if arity > 0 && out.len() > arity {
            let args = &out[out.len() - 1 - arity..out.len() - 1];
            if args.iter().all(|o| matches!(o, Op::Const(_))) {
                let tail: Vec<Op> = out.drain(out.len() - 1 - arity..).collect();
                let v = Expr {
                    ops: tail,
                    depth: MAX_DEPTH,
                    source: String::new(),
                }
                .eval([0.0; 3]);
                out.push(Op::Const(v));
            }
        }
    }
    out
}

struct Parser<'a> {
    s: &'a [u8],
    pos: usize,
    ops: Vec<Op>,
    /// How many `unary` calls are open: every nesting (brackets, signs, powers, arguments)
    /// passes through it.
    nesting: usize,
}

impl Parser<'_> {
    fn err(&self, message: String) -> ExprError {
        ExprError {
            message,
            offset: self.pos,
        }
    }

    fn skip_ws(&mut self) {
        while self.pos < self.s.len() && self.s[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
    }

    fn peek(&mut self) -> Option<u8> {
        self.skip_ws();
        self.s.get(self.pos).copied()
    }

    fn expr(&mut self) -> Result<(), ExprError> {
        self.term()?;
        while let Some(c @ (b'+' | b'-')) = self.peek() {
            self.pos += 1;
            self.term()?;
            self.ops.push(if c == b'+' { Op::Add } else { Op::Sub });
        }
        Ok(())
    }

    fn term(&mut self) -> Result<(), ExprError> {
        self.unary()?;
        while let Some(c @ (b'*' | b'/')) = self.peek() {
            self.pos += 1;
            self.unary()?;
            self.ops.push(if c == b'*' { Op::Mul } else { Op::Div });
        }
        Ok(())
    }

    fn unary(&mut self) -> Result<(), ExprError> {
        if self.nesting >= MAX_NESTING {
            return Err(self.err(format!(
                "expression nested too deeply (more than {MAX_NESTING} levels of brackets, \
                 signs or powers)"
            )));
        }
        self.nesting += 1;
        let done = self.signed();
        self.nesting -= 1;
        done
    }

    // -x^2 is -(x^2), as in mathematics and in Gmsh.
    fn signed(&mut self) -> Result<(), ExprError> {
        match self.peek() {
            Some(b'-') => {
                self.pos += 1;
                self.unary()?;
                self.ops.push(Op::Neg);
                Ok(())
            }
            Some(b'+') => {
                self.pos += 1;
                self.unary()
            }
            _ => self.power(),
        }
    }

    fn power(&mut self) -> Result<(), ExprError> {
        self.atom()?;
        if self.peek() == Some(b'^') {
            self.pos += 1;
            self.unary()?; // right associative: 2^3^2 = 2^(3^2)
            self.ops.push(Op::Pow);
        }
        Ok(())
    }

    fn atom(&mut self) -> Result<(), ExprError> {
        match self.peek() {
            None => Err(self.err("unexpected end of expression".into())),
            Some(b'(') => {
                self.pos += 1;
                self.expr()?;
                self.expect(b')')
            }
            Some(c) if c.is_ascii_digit() || c == b'.' => self.number(),
            Some(c) if c.is_ascii_alphabetic() || c == b'_' => self.name(),
            Some(c) => Err(self.err(format!("unexpected '{}'", c as char))),
        }
    }

    fn expect(&mut self, c: u8) -> Result<(), ExprError> {
        if self.peek() == Some(c) {
            self.pos += 1;
            Ok(())
        } else {
            Err(self.err(format!("expected '{}'", c as char)))
        }
    }

    fn number(&mut self) -> Result<(), ExprError> {
        let start = self.pos;
        let s = self.s;
        let digits = |p: &mut usize| {
            while *p < s.len() && s[*p].is_ascii_digit() {
                *p += 1;
            }
        };
        digits(&mut self.pos);
        if self.pos < s.len() && s[self.pos] == b'.' {
            self.pos += 1;
            digits(&mut self.pos);
        }
        if self.pos < s.len() && (s[self.pos] == b'e' || s[self.pos] == b'E') {
            let mut p = self.pos + 1;
            if p < s.len() && (s[p] == b'+' || s[p] == b'-') {
                p += 1;
            }
            if p < s.len() && s[p].is_ascii_digit() {
                digits(&mut p);
                self.pos = p;
            }
        }
        let text = std::str::from_utf8(&s[start..self.pos]).unwrap_or("");
        match text.parse::<f64>() {
            Ok(v) => {
                self.ops.push(Op::Const(v));
                Ok(())
            }
            Err(_) => Err(ExprError {
                message: format!("bad number '{text}'"),
                offset: start,
            }),
        }
    }

    fn name(&mut self) -> Result<(), ExprError> {
        let start = self.pos;
        while self.pos < self.s.len()
            && (self.s[self.pos].is_ascii_alphanumeric() || self.s[self.pos] == b'_')
        {
            self.pos += 1;
        }
        let name = std::str::from_utf8(&self.s[start..self.pos]).unwrap_or("");
        let var = match name {
            "x" => Some(0),
            "y" => Some(1),
            "z" => Some(2),
            _ => None,
        };
        if let Some(k) = var {
            self.ops.push(Op::Var(k));
            return Ok(());
        }
        if name == "pi" {
            self.ops.push(Op::Const(std::f64::consts::PI));
            return Ok(());
        }
        let func = match name {
            "sqrt" => Some(Func::Sqrt),
            "abs" => Some(Func::Abs),
            "exp" => Some(Func::Exp),
            "ln" => Some(Func::Ln),
            "sin" => Some(Func::Sin),
            "cos" => Some(Func::Cos),
            "tan" => Some(Func::Tan),
            _ => None,
        };
        let variadic = matches!(name, "min" | "max");
        if func.is_none() && !variadic {
            return Err(ExprError {
                message: format!(
                    "unknown name '{name}' (variables: x y z; functions: sqrt abs exp ln sin cos tan min max)"
                ),
                offset: start,
            });
        }
        self.expect(b'(')?;
        let mut args = 1usize;
        self.expr()?;
        while self.peek() == Some(b',') {
            self.pos += 1;
            self.expr()?;
            args += 1;
        }
        self.expect(b')')?;
        match func {
            Some(f) if args == 1 => self.ops.push(Op::Call(f)),
            Some(_) => {
                return Err(ExprError {
                    message: format!("{name} takes one argument, {args} given"),
                    offset: start,
                })
            }
            None if !(2..=255).contains(&args) => {
                return Err(ExprError {
                    message: format!("{name} takes 2 or more arguments, {args} given"),
                    offset: start,
                })
            }
            None if name == "min" => self.ops.push(Op::Min(args as u8)),
            None => self.ops.push(Op::Max(args as u8)),
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ev(s: &str, p: [f64; 3]) -> f64 {
        Expr::parse(s).unwrap().eval(p)
    }

    /// A program deeper than the shallow stack runs on the deep one, with the same value.
    #[test]
    fn deep_programs_evaluate() {
        let e = Expr::parse("1+(2+(3+(4+(5+(6+(7+(8+(9+(10+x)))))))))").unwrap();
        assert!(e.depth > SHALLOW);
        assert_eq!(e.eval([0.5, 0.0, 0.0]), 55.5);
        let f = Expr::parse("1+(2+(3+x))").unwrap();
        assert!(f.depth <= SHALLOW);
        assert_eq!(f.eval([0.5, 0.0, 0.0]), 6.5);
    }

    /// Nesting far beyond any size field is refused with a message, on a worker thread's stack
    /// too (200,000 brackets had overflowed it); 255 brackets still parse.
    #[test]
    fn absurd_nesting_is_refused_not_overflowed() {
        let run = || {
            let nested = |n: usize, open: &str, close: &str| {
                format!("{}0.1{}", open.repeat(n), close.repeat(n))
            };
            assert_eq!(
                Expr::parse(&nested(255, "(", ")")).unwrap().eval([0.0; 3]),
                0.1
            );
            for s in [
                nested(200_000, "(", ")"),
                nested(200_000, "-", ""),
                nested(200_000, "2^", ""),
                nested(200_000, "min(1,", ")"),
            ] {
                let e = Expr::parse(&s).unwrap_err();
                assert!(e
                    .message
                    .starts_with("expression nested too deeply (more than 256"));
            }
        };
        std::thread::Builder::new()
            .stack_size(1 << 20)
            .spawn(run)
            .unwrap()
            .join()
            .unwrap();
    }

    #[test]
    fn precedence_and_associativity() {
        assert_eq!(ev("1 + 2 * 3", [0.0; 3]), 7.0);
        assert_eq!(ev("2^3^2", [0.0; 3]), 512.0);
        assert_eq!(ev("-2^2", [0.0; 3]), -4.0);
        assert_eq!(ev("(1+2)*3 - 4/2", [0.0; 3]), 7.0);
        assert_eq!(ev("2*-3", [0.0; 3]), -6.0);
        assert_eq!(ev("1e-3 * 2E+2", [0.0; 3]), 0.2);
    }

    /// A square is the rounded product, not the library's pow (glibc's is an ulp above it at
    /// this x); the other powers are pow's, and -x^2 is still -(x^2).
    #[test]
    fn a_square_is_the_product() {
        let x = -4.7756637141728694e-5_f64;
        let e = Expr::parse("(x - 0)^2").unwrap();
        assert!(e.ops.contains(&Op::Square) && !e.ops.contains(&Op::Pow));
        assert_eq!(e.eval([x, 0.0, 0.0]).to_bits(), (x * x).to_bits());
        assert_eq!(ev("-x^2", [3.0, 0.0, 0.0]), -9.0);
        assert_eq!(ev("x^2^2", [3.0, 0.0, 0.0]), 81.0);
        assert_eq!(ev("3^2", [0.0; 3]), 9.0);
        assert_eq!(ev("x^2.5", [4.0, 0.0, 0.0]), 32.0);
        assert_eq!(ev("2^x", [3.0, 0.0, 0.0]), 8.0);
    }

    #[test]
    fn variables_and_functions() {
        let p = [3.0, 4.0, 12.0];
        assert_eq!(ev("sqrt(x^2 + y^2)", p), 5.0);
        assert_eq!(ev("min(10, x, y, z)", p), 3.0);
        assert_eq!(ev("max(x, z)", p), 12.0);
        assert!((ev("ln(exp(z))", p) - 12.0).abs() < 1e-12);
        assert_eq!(ev("abs(x - z)", p), 9.0);
        let e = Expr::parse("min(0.05, 0.004 + 0.2*sqrt((x-0.5)^2 + (y-0.5)^2))").unwrap();
        assert!((e.eval([0.5, 0.5, 0.0]) - 0.004).abs() < 1e-15);
        assert!(e.uses('x') && e.uses('y') && !e.uses('z'));
    }

    #[test]
    fn constants_fold() {
        let e = Expr::parse("2 * (3 + 4) - sqrt(16)").unwrap();
        assert_eq!(e.constant(), Some(10.0));
        let e = Expr::parse("x * (1 + 1)").unwrap();
        assert_eq!(e.constant(), None);
        assert_eq!(e.eval([2.0, 0.0, 0.0]), 4.0);
    }

    #[test]
    fn errors_name_the_place() {
        let e = Expr::parse("1 + foo(x)").unwrap_err();
        assert!(e.message.starts_with("unknown name 'foo'"), "{e}");
        assert_eq!(e.offset, 4);
        assert_eq!(
            Expr::parse("1 +").unwrap_err().message,
            "unexpected end of expression"
        );
        assert_eq!(Expr::parse("(1 + 2").unwrap_err().message, "expected ')'");
        assert_eq!(Expr::parse("1 2").unwrap_err().message, "unexpected '2'");
        assert_eq!(
            Expr::parse("sqrt(1, 2)").unwrap_err().message,
            "sqrt takes one argument, 2 given"
        );
        assert_eq!(
            Expr::parse("min(1)").unwrap_err().message,
            "min takes 2 or more arguments, 1 given"
        );
    }

    #[test]
    fn nan_propagates_through_min() {
        assert!(ev("min(1, sqrt(-1))", [0.0; 3]).is_nan());
    }
}
