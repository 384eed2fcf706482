//! The node vocabulary of the expression DAG.

use crate::number::Number;

/// Handle of a node in a [`crate::Pool`]. Equal ids mean structurally equal expressions.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub struct ExprId(pub(crate) u32);

impl ExprId {
    /// Position of the node in its pool, usable as a dense index for side tables.
    pub fn index(self) -> usize {
        self.0 as usize
    }
}

/// The built-in functions of the model language.
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum Func {
    /// `sin(x)`.
    Sin,
    /// `cos(x)`.
    Cos,
    /// `tan(x)`.
    Tan,
    /// `exp(x)`.
    Exp,
    /// Natural logarithm `log(x)`.
    Log,
    /// `sqrt(x)`; the pool stores it as `x^(1/2)`, so no `Fn(Sqrt, ..)` node is ever built.
    Sqrt,
    /// `atan(x)`.
    Atan,
    /// `atan2(y, x)`.
    Atan2,
    /// `tanh(x)`.
    Tanh,
    /// `abs(x)`.
    Abs,
    /// Fortran `SIGN(a, b)`: `|a|` with the sign of `b`, `+|a|` when `b == 0`.
    Sign,
    /// Fortran `AINT(x)`: truncation toward zero.
    Aint,
    /// `min(a, b, ...)`, at least one argument; `min(a, rest) = if a <= min(rest) then a else
    /// min(rest)`, which fixes the result when an argument is NaN.
    Min,
    /// `max(a, b, ...)`, at least one argument; like `min` with `>=`.
    Max,
}

const ALL_FUNCS: [Func; 14] = [
    Func::Sin,
    Func::Cos,
    Func::Tan,
    Func::Exp,
    Func::Log,
    Func::Sqrt,
    Func::Atan,
    Func::Atan2,
    Func::Tanh,
    Func::Abs,
    Func::Sign,
    Func::Aint,
    Func::Min,
    Func::Max,
];

impl Func {
    /// Number of arguments; `None` for the variadic `min`/`max` (which take at least one).
    pub fn arity(self) -> Option<usize> {
        match self {
            Func::Atan2 | Func::Sign => Some(2),
            Func::Min | Func::Max => None,
            _ => Some(1),
        }
    }

    /// The name as written in the language.
    pub fn name(self) -> &'static str {
        match self {
            Func::Sin => "sin",
            Func::Cos => "cos",
            Func::Tan => "tan",
            Func::Exp => "exp",
            Func::Log => "log",
            Func::Sqrt => "sqrt",
            Func::Atan => "atan",
            Func::Atan2 => "atan2",
            Func::Tanh => "tanh",
            Func::Abs => "abs",
            Func::Sign => "sign",
            Func::Aint => "aint",
            Func::Min => "min",
            Func::Max => "max",
        }
    }

    /// The function with this language name, if any.
    pub fn from_name(name: &str) -> Option<Func> {
        ALL_FUNCS.into_iter().find(|f| f.name() == name)
    }

    /// Every function, in declaration order.
    pub fn all() -> &'static [Func] {
        &ALL_FUNCS
    }
}

/// A comparison operator; comparisons evaluate to 1 (true) or 0 (false).
#[derive(Copy, Clone, PartialEq, Eq, Hash, PartialOrd, Ord, Debug)]
pub enum CmpOp {
    /// `<`
    Lt,
    /// `<=`
    Le,
    /// `>`
    Gt,
    /// `>=`
    Ge,
    /// `==`
    Eq,
    /// `!=`
    Ne,
}

impl CmpOp {
    /// The operator as written in the language.
    pub fn symbol(self) -> &'static str {
        match self {
            CmpOp::Lt => "<",
            CmpOp::Le => "<=",
            CmpOp::Gt => ">",
            CmpOp::Ge => ">=",
            CmpOp::Eq => "==",
            CmpOp::Ne => "!=",
        }
    }

    /// Apply the comparison to two values (IEEE semantics: every comparison with NaN but `!=`
    /// is false).
    pub fn apply(self, a: f64, b: f64) -> bool {
        match self {
            CmpOp::Lt => a < b,
            CmpOp::Le => a <= b,
            CmpOp::Gt => a > b,
            CmpOp::Ge => a >= b,
            CmpOp::Eq => a == b,
            CmpOp::Ne => a != b,
        }
    }
}

/// One node of the DAG. Children are always canonical nodes of the same pool.
#[derive(Clone, PartialEq, Eq, Hash, Debug)]
pub enum Node {
    /// A numeric constant.
    Num(Number),
    /// A named symbol; names may carry primes (`q1'`, `q1''`).
    Sym(String),
    /// A sum of at least two terms: flattened, like terms collected, ordered by the id of each
    /// term's non-numeric part, the constant (if any) first.
    Add(Box<[ExprId]>),
    /// A product of at least two factors: flattened, like bases collected, the numeric
    /// coefficient (if not 1) first, then the other factors ordered by id.
    Mul(Box<[ExprId]>),
    /// `base ^ exponent`; division `a/b` is `a*b^-1`, `sqrt(x)` is `x^(1/2)`.
    Pow(ExprId, ExprId),
    /// A function application with the arity of [`Func::arity`].
    Fn(Func, Box<[ExprId]>),
    /// A comparison, boolean-valued.
    Cmp(CmpOp, ExprId, ExprId),
    /// Logical and (operands ordered by id).
    And(ExprId, ExprId),
    /// Logical or (operands ordered by id).
    Or(ExprId, ExprId),
    /// Logical negation.
    Not(ExprId),
    /// `if cond then a else b`.
    If(ExprId, ExprId, ExprId),
}

impl Node {
    /// Call `f` on every child, in order.
    pub fn for_each_child(&self, mut f: impl FnMut(ExprId)) {
        match self {
            Node::Num(_) | Node::Sym(_) => {}
            Node::Add(xs) | Node::Mul(xs) | Node::Fn(_, xs) => xs.iter().copied().for_each(f),
            Node::Pow(a, b) | Node::Cmp(_, a, b) | Node::And(a, b) | Node::Or(a, b) => {
                f(*a);
                f(*b);
            }
            Node::Not(a) => f(*a),
            Node::If(c, a, b) => {
                f(*c);
                f(*a);
                f(*b);
            }
        }
    }

    /// Is this node boolean-valued (a comparison or a logical connective)?
    pub fn is_boolean(&self) -> bool {
        matches!(
            self,
            Node::Cmp(..) | Node::And(..) | Node::Or(..) | Node::Not(_)
        )
    }
}
