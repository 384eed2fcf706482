//! `Pool::factor_for_evaluation`: the rule table (input, rewritten form as printed), the
//! numbers (rewritten against original at random points), and the operation counts on the
//! n-link pendulum's mass matrix.

mod common;

use common::{nlink, NLink};
use ergon_sym::{ExprId, Func, Node, Pool};

/// A small recursive-descent reader of the printed syntax (`+ - * / ^`, parentheses,
/// numbers, names with primes, one- and two-argument functions), so that the rule table can
/// be written as text.
struct Reader<'a> {
    s: &'a [u8],
    i: usize,
}

impl Reader<'_> {
    fn peek(&mut self) -> Option<u8> {
        while self.s.get(self.i) == Some(&b' ') {
            self.i += 1;
        }
        self.s.get(self.i).copied()
    }
    fn eat(&mut self, c: u8) -> bool {
        if self.peek() == Some(c) {
            self.i += 1;
            true
        } else {
            false
        }
    }
    fn sum(&mut self, p: &mut Pool) -> ExprId {
        let mut acc = self.product(p);
        loop {
            if self.eat(b'+') {
                let t = self.product(p);
                acc = p.add(acc, t);
            } else if self.eat(b'-') {
                let t = self.product(p);
                acc = p.sub(acc, t);
            } else {
                return acc;
            }
        }
    }
    fn product(&mut self, p: &mut Pool) -> ExprId {
        let mut acc = self.unary(p);
        loop {
            if self.eat(b'*') {
                let f = self.unary(p);
                acc = p.mul(acc, f);
            } else if self.eat(b'/') {
                let f = self.unary(p);
                acc = p.div(acc, f);
            } else {
                return acc;
            }
        }
    }
    fn unary(&mut self, p: &mut Pool) -> ExprId {
        if self.eat(b'-') {
            let a = self.unary(p);
            return p.neg(a);
        }
        let base = self.atom(p);
        if self.eat(b'^') {
            let e = self.unary(p);
            return p.pow(base, e);
        }
        base
    }
    fn atom(&mut self, p: &mut Pool) -> ExprId {
        if self.eat(b'(') {
            let e = self.sum(p);
            assert!(self.eat(b')'), "missing )");
            return e;
        }
        let start = self.i;
        let c = self.peek().expect("an operand");
        if c.is_ascii_digit() {
            while self
                .s
                .get(self.i)
                .is_some_and(|c| c.is_ascii_digit() || *c == b'.')
            {
                self.i += 1;
            }
            let text = std::str::from_utf8(&self.s[start..self.i]).unwrap();
            return p.num(text.parse().unwrap());
        }
        while self
            .s
            .get(self.i)
            .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_' || *c == b'\'')
        {
            self.i += 1;
        }
        let name = std::str::from_utf8(&self.s[start..self.i]).unwrap();
        if self.eat(b'(') {
            let mut args = vec![self.sum(p)];
            while self.eat(b',') {
                args.push(self.sum(p));
            }
            assert!(self.eat(b')'), "missing ) after arguments");
            let f = Func::from_name(name).expect("a known function");
            return p.func(f, &args).expect("a valid call");
        }
        p.symbol(name)
    }
}

fn read(p: &mut Pool, text: &str) -> ExprId {
    let mut r = Reader {
        s: text.as_bytes(),
        i: 0,
    };
    let e = r.sum(p);
    assert_eq!(r.peek(), None, "trailing input in {text}");
    e
}

/// The rule table: each input with the printed form of its rewrite.
#[test]
fn rule_table() {
    let cases = [
        // a*x + a*y = a*(x + y)
        ("a*x + a*y", "a*(x + y)"),
        // the factor shared by the most terms comes out first, then the rest again
        ("a*b*x + a*b*y + a*z", "a*(z + b*(x + y))"),
        // a common coefficient comes out with the factor
        ("2*a*x + 2*a*y", "2*a*(x + y)"),
        // different coefficients stay inside
        ("2*a*x + 3*a*y", "a*(2*x + 3*y)"),
        // powers: the lower one comes out
        ("x^2*a + x^3*b", "x^2*(a + x*b)"),
        // shared denominators: one division
        ("a/d + b/d + c", "c + (a + b)/d"),
        // sin^2 + cos^2 pairs with equal cofactors
        ("m*l^2*cos(q)^2 + m*l^2*sin(q)^2", "m*l^2"),
        ("2*cos(q)^2*k + 2*sin(q)^2*k + j", "2*k + j"),
        // unequal cofactors are not a pair
        ("2*cos(q)^2 + 3*sin(q)^2", "2*cos(q)^2 + 3*sin(q)^2"),
        // nothing shared: unchanged
        ("a*x + b*y", "a*x + b*y"),
        // inside function arguments too
        ("sin(a*x + a*y)", "sin(a*(x + y))"),
        // but not below a discontinuity: its argument names the frozen mode
        ("abs(a*x + a*y) + a*z", "abs(a*x + a*y) + a*z"),
        ("min(a*x + a*y, 1)*a + a", "a*(min(1, a*x + a*y) + 1)"),
    ];
    let mut wrong = Vec::new();
    for (input, want) in cases {
        let mut p = Pool::new();
        let e = read(&mut p, input);
        let r = p.factor_for_evaluation(&[e])[0];
        let got = p.display(r).to_string();
        if got != want {
            wrong.push(format!("{input}: got {got}, want {want}"));
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// Binary operations of the distinct nodes below `roots`, as the lowering emits them: an
/// `n`-ary sum or product is `n - 1` of them, a power or a function one.
fn cost(p: &Pool, roots: &[ExprId]) -> usize {
    let mut seen = std::collections::HashSet::new();
    let mut stack = roots.to_vec();
    let mut n = 0;
    while let Some(e) = stack.pop() {
        if !seen.insert(e) {
            continue;
        }
        n += match p.node(e) {
            Node::Num(_) | Node::Sym(_) => 0,
            Node::Add(xs) | Node::Mul(xs) => xs.len() - 1,
            _ => 1,
        };
        p.node(e).for_each_child(|c| stack.push(c));
    }
    n
}

struct Lcg(u64);

impl Lcg {
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        lo + (hi - lo) * ((self.0 >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// The n-link pendulum's mass matrix and the gradient of its kinetic energy (velocity
/// terms), as Lagrange's method derives them.
fn pendulum(p: &mut Pool, n: usize) -> (Vec<ExprId>, Vec<ExprId>) {
    let NLink { q, qd, kinetic, .. } = nlink(p, n);
    let mut mass = Vec::new();
    let mut grad = Vec::new();
    for i in 0..n {
        let g = p.diff(kinetic, qd[i]);
        for &v in &qd[i..] {
            mass.push(p.diff(g, v));
        }
        grad.push(p.diff(kinetic, q[i]));
    }
    (mass, grad)
}

#[test]
fn the_pendulum_equations_agree_at_random_points_with_fewer_operations() {
    let mut rng = Lcg(5);
    for n in [3usize, 6, 10] {
        let mut p = Pool::new();
        let (mass, grad) = pendulum(&mut p, n);
        let roots: Vec<ExprId> = mass.iter().chain(&grad).copied().collect();
        let factored = p.factor_for_evaluation(&roots);
        let (before, after) = (cost(&p, &roots), cost(&p, &factored));
        eprintln!("n = {n}: {before} -> {after}");
        assert!(
            3 * after < 2 * before,
            "n = {n}: {before} operations before, {after} after"
        );
        let mut labels = vec!["m".to_string(), "l".to_string()];
        labels.extend((1..=n).map(|i| format!("q{i}")));
        labels.extend((1..=n).map(|i| format!("q{i}'")));
        let names: Vec<ExprId> = labels.iter().map(|s| p.symbol(s)).collect();
        for _ in 0..50 {
            let vals: Vec<f64> = names.iter().map(|_| rng.uniform(-2.0, 2.0)).collect();
            let env = |s: ExprId| names.iter().position(|&x| x == s).map(|k| vals[k]);
            for (&a, &b) in roots.iter().zip(&factored) {
                let (x, y) = (p.eval(a, &env).unwrap(), p.eval(b, &env).unwrap());
                // Terms are of order m·l²·q'² ≤ 16 here; the difference is rounding.
                assert!(
                    (x - y).abs() <= 1e-12 * x.abs().max(16.0),
                    "n = {n}: {x:e} vs {y:e}"
                );
            }
        }
    }
}

#[test]
fn random_sums_of_products_agree() {
    // Sums of products of a few symbols and sin/cos squares, with random coefficients: every
    // shape of sharing the greedy rule meets.
    let mut rng = Lcg(11);
    let mut p = Pool::new();
    let syms: Vec<ExprId> = ["a", "b", "c", "d", "u"]
        .iter()
        .map(|s| p.symbol(s))
        .collect();
    let u = syms[4];
    let (s2, c2) = {
        let (s, c) = (p.sin(u), p.cos(u));
        (p.powi(s, 2), p.powi(c, 2))
    };
    for _ in 0..200 {
        let mut terms = Vec::new();
        for _ in 0..(2 + (rng.uniform(0.0, 8.0) as usize)) {
            let mut f = vec![p.int(1 + rng.uniform(0.0, 3.0) as i64)];
            for &s in &syms[..4] {
                let k = rng.uniform(-1.5, 3.0) as i64;
                if k != 0 {
                    f.push(p.powi(s, k));
                }
            }
            match rng.uniform(0.0, 3.0) as u32 {
                0 => f.push(s2),
                1 => f.push(c2),
                _ => {}
            }
            terms.push(p.product(&f));
        }
        let e = p.sum(&terms);
        let r = p.factor_for_evaluation(&[e])[0];
        assert!(
            cost(&p, &[r]) <= cost(&p, &[e]),
            "{} ({}) became {} ({})",
            p.display(e),
            cost(&p, &[e]),
            p.display(r),
            cost(&p, &[r])
        );
        for _ in 0..5 {
            let vals: Vec<f64> = syms.iter().map(|_| rng.uniform(0.5, 2.0)).collect();
            let env = |s: ExprId| syms.iter().position(|&x| x == s).map(|k| vals[k]);
            let (x, y) = (p.eval(e, &env).unwrap(), p.eval(r, &env).unwrap());
            assert!(
                (x - y).abs() <= 1e-12 * x.abs(),
                "{} vs {}: {x:e} vs {y:e}",
                p.display(e),
                p.display(r)
            );
        }
    }
}
