//! Canonicalization rule table: each case is built with the constructors and compared with its
//! expected printed form (and, where useful, with the id of another construction).

use ergon_sym::{CmpOp, ExprId, Func, Pool};

struct S {
    p: Pool,
    x: ExprId,
    y: ExprId,
    z: ExprId,
}

fn setup() -> S {
    let mut p = Pool::new();
    let x = p.symbol("x");
    let y = p.symbol("y");
    let z = p.symbol("z");
    S { p, x, y, z }
}

type Case = (&'static str, fn(&mut S) -> ExprId, &'static str);

const CASES: &[Case] = &[
    (
        "x+0",
        |s| {
            let z = s.p.zero();
            s.p.add(s.x, z)
        },
        "x",
    ),
    (
        "x*1",
        |s| {
            let o = s.p.one();
            s.p.mul(s.x, o)
        },
        "x",
    ),
    (
        "x*0",
        |s| {
            let z = s.p.zero();
            s.p.mul(s.x, z)
        },
        "0",
    ),
    ("x-x", |s| s.p.sub(s.x, s.x), "0"),
    ("x/x", |s| s.p.div(s.x, s.x), "1"),
    (
        "2x+3x",
        |s| {
            let (a, b) = (s.p.int(2), s.p.int(3));
            let (a, b) = (s.p.mul(a, s.x), s.p.mul(b, s.x));
            s.p.add(a, b)
        },
        "5*x",
    ),
    ("x+x", |s| s.p.add(s.x, s.x), "2*x"),
    (
        "x*x^2",
        |s| {
            let x2 = s.p.powi(s.x, 2);
            s.p.mul(s.x, x2)
        },
        "x^3",
    ),
    ("x*x", |s| s.p.mul(s.x, s.x), "x^2"),
    (
        "x^2/x^3",
        |s| {
            let (a, b) = (s.p.powi(s.x, 2), s.p.powi(s.x, 3));
            s.p.div(a, b)
        },
        "1/x",
    ),
    ("x^1", |s| s.p.powi(s.x, 1), "x"),
    ("x^0", |s| s.p.powi(s.x, 0), "1"),
    (
        "1^x",
        |s| {
            let o = s.p.one();
            s.p.pow(o, s.x)
        },
        "1",
    ),
    (
        "(x^2)^3",
        |s| {
            let a = s.p.powi(s.x, 2);
            s.p.powi(a, 3)
        },
        "x^6",
    ),
    (
        "(x^2)^(1/2) stays",
        |s| {
            let a = s.p.powi(s.x, 2);
            s.p.sqrt(a)
        },
        "sqrt(x^2)",
    ),
    (
        "sqrt(x)^2",
        |s| {
            let a = s.p.sqrt(s.x);
            s.p.powi(a, 2)
        },
        "x",
    ),
    (
        "sqrt(x)*sqrt(x)",
        |s| {
            let a = s.p.sqrt(s.x);
            s.p.mul(a, a)
        },
        "x",
    ),
    (
        "(x*y)^2",
        |s| {
            let a = s.p.mul(s.x, s.y);
            s.p.powi(a, 2)
        },
        "x^2*y^2",
    ),
    (
        "xy/(xy)",
        |s| {
            let a = s.p.mul(s.x, s.y);
            s.p.div(a, a)
        },
        "1",
    ),
    (
        "1/2+1/3",
        |s| {
            let (a, b) = (s.p.rational(1, 2), s.p.rational(1, 3));
            s.p.add(a, b)
        },
        "5/6",
    ),
    ("2/4", |s| s.p.rational(2, 4), "1/2"),
    (
        "(2/3)^-2",
        |s| {
            let a = s.p.rational(2, 3);
            s.p.powi(a, -2)
        },
        "9/4",
    ),
    (
        "4^(1/2)",
        |s| {
            let a = s.p.int(4);
            s.p.sqrt(a)
        },
        "2",
    ),
    (
        "0.5+0.5",
        |s| {
            let a = s.p.num(0.5);
            s.p.add(a, a)
        },
        "1",
    ),
    (
        "0.25+1/2",
        |s| {
            let (a, b) = (s.p.num(0.25), s.p.rational(1, 2));
            s.p.add(a, b)
        },
        "0.75",
    ),
    ("num(3.0)", |s| s.p.num(3.0), "3"),
    ("1e-5", |s| s.p.num(1e-5), "1e-5"),
    (
        "x/2",
        |s| {
            let t = s.p.int(2);
            s.p.div(s.x, t)
        },
        "1/2*x",
    ),
    (
        "2*(x+y) stays",
        |s| {
            let t = s.p.int(2);
            let a = s.p.add(s.x, s.y);
            s.p.mul(t, a)
        },
        "2*(x + y)",
    ),
    (
        "(x+y)-(x+y)",
        |s| {
            let a = s.p.add(s.x, s.y);
            s.p.sub(a, a)
        },
        "0",
    ),
    (
        "x+2*(x+y)",
        |s| {
            let t = s.p.int(2);
            let a = s.p.add(s.x, s.y);
            let b = s.p.mul(t, a);
            s.p.add(s.x, b)
        },
        "3*x + 2*y",
    ),
    (
        "-(x+y)",
        |s| {
            let a = s.p.add(s.x, s.y);
            s.p.neg(a)
        },
        "-(x + y)",
    ),
    ("x-y", |s| s.p.sub(s.x, s.y), "x - y"),
    ("y-x", |s| s.p.sub(s.y, s.x), "y - x"),
    (
        "-x-y",
        |s| {
            let a = s.p.neg(s.x);
            s.p.sub(a, s.y)
        },
        "-x - y",
    ),
    (
        "x+1",
        |s| {
            let o = s.p.one();
            s.p.add(o, s.x)
        },
        "x + 1",
    ),
    (
        "x-1",
        |s| {
            let o = s.p.one();
            s.p.sub(s.x, o)
        },
        "x - 1",
    ),
    (
        "--x",
        |s| {
            let a = s.p.neg(s.x);
            s.p.neg(a)
        },
        "x",
    ),
    (
        "-x^2",
        |s| {
            let a = s.p.powi(s.x, 2);
            s.p.neg(a)
        },
        "-x^2",
    ),
    (
        "(-x)^2",
        |s| {
            let a = s.p.neg(s.x);
            s.p.powi(a, 2)
        },
        "x^2",
    ),
    (
        "x*y/z^2",
        |s| {
            let a = s.p.mul(s.x, s.y);
            let b = s.p.powi(s.z, 2);
            s.p.div(a, b)
        },
        "x*y/z^2",
    ),
    (
        "x/(2*y*z)",
        |s| {
            let t = s.p.int(2);
            let d = s.p.product(&[t, s.y, s.z]);
            s.p.div(s.x, d)
        },
        "x/(2*y*z)",
    ),
    (
        "x^y*x^z",
        |s| {
            let (a, b) = (s.p.pow(s.x, s.y), s.p.pow(s.x, s.z));
            s.p.mul(a, b)
        },
        "x^(y + z)",
    ),
    (
        "x^-y",
        |s| {
            let n = s.p.neg(s.y);
            s.p.pow(s.x, n)
        },
        "1/x^y",
    ),
    (
        "sin(-x)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.sin(a)
        },
        "-sin(x)",
    ),
    (
        "cos(-x)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.cos(a)
        },
        "cos(x)",
    ),
    (
        "tan(-2x)",
        |s| {
            let t = s.p.int(-2);
            let a = s.p.mul(t, s.x);
            s.p.tan(a)
        },
        "-tan(2*x)",
    ),
    (
        "sin(y-x) = -sin(x-y)",
        |s| {
            let a = s.p.sub(s.y, s.x);
            s.p.sin(a)
        },
        "-sin(x - y)",
    ),
    (
        "cos(y-x)",
        |s| {
            let a = s.p.sub(s.y, s.x);
            s.p.cos(a)
        },
        "cos(x - y)",
    ),
    (
        "abs(-x)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.abs(a)
        },
        "abs(x)",
    ),
    (
        "abs(abs(x))",
        |s| {
            let a = s.p.abs(s.x);
            s.p.abs(a)
        },
        "abs(x)",
    ),
    (
        "atan(-x)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.atan(a)
        },
        "-atan(x)",
    ),
    (
        "tanh(-x)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.tanh(a)
        },
        "-tanh(x)",
    ),
    (
        "aint(-x)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.aint(a)
        },
        "-aint(x)",
    ),
    (
        "sign(-x, y)",
        |s| {
            let a = s.p.neg(s.x);
            s.p.sign(a, s.y)
        },
        "sign(x, y)",
    ),
    (
        "sign(x, -y) kept",
        |s| {
            let a = s.p.neg(s.y);
            s.p.sign(s.x, a)
        },
        "sign(x, -y)",
    ),
    (
        "sin(0)",
        |s| {
            let z = s.p.zero();
            s.p.sin(z)
        },
        "0",
    ),
    (
        "cos(0)",
        |s| {
            let z = s.p.zero();
            s.p.cos(z)
        },
        "1",
    ),
    (
        "exp(1)",
        |s| {
            let o = s.p.one();
            s.p.exp(o)
        },
        "2.718281828459045",
    ),
    (
        "log(0) kept",
        |s| {
            let z = s.p.zero();
            s.p.log(z)
        },
        "log(0)",
    ),
    (
        "sign(3, -2)",
        |s| {
            let (a, b) = (s.p.int(3), s.p.int(-2));
            s.p.sign(a, b)
        },
        "-3",
    ),
    (
        "sign(-3, 0)",
        |s| {
            let (a, b) = (s.p.int(-3), s.p.int(0));
            s.p.sign(a, b)
        },
        "3",
    ),
    (
        "aint(-2.5)",
        |s| {
            let a = s.p.num(-2.5);
            s.p.aint(a)
        },
        "-2",
    ),
    (
        "min(x, min(y, 2), 3, x)",
        |s| {
            let (two, three) = (s.p.int(2), s.p.int(3));
            let inner = s.p.func(Func::Min, &[s.y, two]).unwrap();
            s.p.func(Func::Min, &[s.x, inner, three, s.x]).unwrap()
        },
        "min(x, y, 2)",
    ),
    ("max(x)", |s| s.p.func(Func::Max, &[s.x]).unwrap(), "x"),
    (
        "max(1, 5, -2)",
        |s| {
            let v = [s.p.int(1), s.p.int(5), s.p.int(-2)];
            s.p.func(Func::Max, &v).unwrap()
        },
        "5",
    ),
    (
        "0^-1 kept",
        |s| {
            let z = s.p.zero();
            s.p.powi(z, -1)
        },
        "1/0",
    ),
    (
        "not not c",
        |s| {
            let c = s.p.cmp(CmpOp::Lt, s.x, s.y);
            let n = s.p.not(c);
            s.p.not(n)
        },
        "x < y",
    ),
    (
        "not x<y",
        |s| {
            let c = s.p.cmp(CmpOp::Lt, s.x, s.y);
            s.p.not(c)
        },
        "not x < y",
    ),
    (
        "2 < 3",
        |s| {
            let (a, b) = (s.p.int(2), s.p.int(3));
            s.p.cmp(CmpOp::Lt, a, b)
        },
        "1",
    ),
    (
        "if 1 then x else y",
        |s| {
            let o = s.p.one();
            s.p.ite(o, s.x, s.y)
        },
        "x",
    ),
    (
        "if 0 then x else y",
        |s| {
            let z = s.p.zero();
            s.p.ite(z, s.x, s.y)
        },
        "y",
    ),
    (
        "if c then x else x",
        |s| {
            let c = s.p.cmp(CmpOp::Gt, s.x, s.z);
            s.p.ite(c, s.x, s.x)
        },
        "x",
    ),
    (
        "if not c then x else y",
        |s| {
            let c = s.p.cmp(CmpOp::Gt, s.x, s.z);
            let n = s.p.not(c);
            s.p.ite(n, s.x, s.y)
        },
        "if x > z then y else x",
    ),
    (
        "c and 1",
        |s| {
            let c = s.p.cmp(CmpOp::Ge, s.x, s.y);
            let o = s.p.one();
            s.p.and(c, o)
        },
        "x >= y",
    ),
    (
        "c or 1",
        |s| {
            let c = s.p.cmp(CmpOp::Ge, s.x, s.y);
            let o = s.p.one();
            s.p.or(c, o)
        },
        "1",
    ),
    (
        "x and 0",
        |s| {
            let z = s.p.zero();
            s.p.and(s.x, z)
        },
        "0",
    ),
    ("sum([])", |s| s.p.sum(&[]), "0"),
    ("product([])", |s| s.p.product(&[]), "1"),
    (
        "i64 overflow",
        |s| {
            let a = s.p.int(i64::MAX);
            let t = s.p.int(2);
            s.p.mul(a, t)
        },
        "1.8446744073709552e19",
    ),
];

#[test]
fn rule_table() {
    let mut failures = Vec::new();
    for (name, build, want) in CASES {
        let mut s = setup();
        let e = build(&mut s);
        let got = s.p.display(e).to_string();
        if got != *want {
            failures.push(format!("{name}: got `{got}`, want `{want}`"));
        }
    }
    assert!(failures.is_empty(), "\n{}", failures.join("\n"));
}

#[test]
fn argument_order_does_not_matter() {
    let mut s = setup();
    let (x, y, z) = (s.x, s.y, s.z);
    let p = &mut s.p;
    let a = p.sum(&[x, y, z]);
    let b = p.sum(&[z, x, y]);
    assert_eq!(a, b);
    let a = p.product(&[x, y, z]);
    let b = p.product(&[y, z, x]);
    assert_eq!(a, b);
    let s1 = p.sin(x);
    let c1 = p.cos(y);
    let l = p.mul(s1, c1);
    let r = p.mul(c1, s1);
    assert_eq!(l, r);
    let lhs = p.add(l, x);
    let rhs = p.add(x, r);
    assert_eq!(lhs, rhs);
    let a = p.and(s1, c1);
    let b = p.and(c1, s1);
    assert_eq!(a, b);
}

#[test]
fn arity_is_checked() {
    let mut s = setup();
    assert!(s.p.func(Func::Sin, &[s.x, s.y]).is_err());
    assert!(s.p.func(Func::Atan2, &[s.x]).is_err());
    assert!(s.p.func(Func::Min, &[]).is_err());
    assert!(s.p.func(Func::Sign, &[s.x, s.y]).is_ok());
    assert_eq!(Func::from_name("atan2"), Some(Func::Atan2));
    assert_eq!(Func::from_name("nope"), None);
    for &f in Func::all() {
        assert_eq!(Func::from_name(f.name()), Some(f));
    }
}

#[test]
fn symbols_are_interned_and_queries_work() {
    let mut s = setup();
    assert_eq!(s.p.symbol("x"), s.x);
    assert_eq!(s.p.symbol_name(s.x), Some("x"));
    let e = {
        let a = s.p.mul(s.z, s.x);
        s.p.sin(a)
    };
    assert_eq!(s.p.free_symbols(e), vec![s.x, s.z]);
    assert!(s.p.depends_on(e, s.z));
    assert!(!s.p.depends_on(e, s.y));
    // sin(z*x) + (z*x)^2: ops are Mul, Fn, Pow, Add; the shared Mul counts once.
    let a = s.p.mul(s.z, s.x);
    let sq = s.p.powi(a, 2);
    let t = s.p.add(e, sq);
    // (z*x)^2 is z^2*x^2: Mul(z,x), sin, Pow x^2, Pow z^2, Mul, Add
    assert_eq!(s.p.count_ops(&[t]), 6);
}
