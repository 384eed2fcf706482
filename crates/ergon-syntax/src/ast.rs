//! The syntax tree of a model file, with spans on every node.

use crate::span::Span;

/// A name as written, with its span.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Ident {
    /// The name (case-sensitive).
    pub name: String,
    /// Where it is written.
    pub span: Span,
}

/// A prefix operator.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum UnaryOp {
    /// `-x`
    Neg,
    /// `+x`
    Plus,
    /// `not x`
    Not,
}

/// An infix operator.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum BinOp {
    /// `+`
    Add,
    /// `-`
    Sub,
    /// `*`
    Mul,
    /// `/`
    Div,
    /// `^` or `**`
    Pow,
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
    /// `and`
    And,
    /// `or`
    Or,
}

impl BinOp {
    /// The operator as it is written (`**` is shown as `^`).
    pub fn symbol(self) -> &'static str {
        match self {
            BinOp::Add => "+",
            BinOp::Sub => "-",
            BinOp::Mul => "*",
            BinOp::Div => "/",
            BinOp::Pow => "^",
            BinOp::Lt => "<",
            BinOp::Le => "<=",
            BinOp::Gt => ">",
            BinOp::Ge => ">=",
            BinOp::Eq => "==",
            BinOp::Ne => "!=",
            BinOp::And => "and",
            BinOp::Or => "or",
        }
    }

    /// True for the comparisons `< <= > >= == !=`.
    pub fn is_comparison(self) -> bool {
        matches!(
            self,
            BinOp::Lt | BinOp::Le | BinOp::Gt | BinOp::Ge | BinOp::Eq | BinOp::Ne
        )
    }
}

impl UnaryOp {
    /// The operator as it is written.
    pub fn symbol(self) -> &'static str {
        match self {
            UnaryOp::Neg => "-",
            UnaryOp::Plus => "+",
            UnaryOp::Not => "not",
        }
    }
}

/// The shape of an expression.
#[derive(Clone, Debug, PartialEq)]
pub enum ExprKind {
    /// A numeric literal; `text` is exactly as written, so `1/2` can stay exact downstream
    /// (it is a `Binary` `Div` of two `Number`s).
    Number {
        /// The value, as parsed by Rust's `f64` parser.
        value: f64,
        /// The literal as written.
        text: String,
    },
    /// `q`, `q'`, `q''`: a name and the number of primes written directly after it.
    Name {
        /// The name.
        ident: Ident,
        /// Number of time derivatives.
        primes: u8,
    },
    /// `x[i]` (a `[` directly after a name); reserved for indexed families.
    Index {
        /// The indexed name.
        ident: Ident,
        /// The subscripts.
        indices: Vec<Expr>,
    },
    /// `[a, b, c]`; reserved for vectors.
    Vector(Vec<Expr>),
    /// A prefix operator applied to `arg`.
    Unary {
        /// The operator.
        op: UnaryOp,
        /// Its operand.
        arg: Box<Expr>,
    },
    /// An infix operator.
    Binary {
        /// The operator.
        op: BinOp,
        /// Left operand.
        lhs: Box<Expr>,
        /// Right operand.
        rhs: Box<Expr>,
    },
    /// `f(a, b)`.
    Call {
        /// The function name.
        func: Ident,
        /// The arguments in order.
        args: Vec<Expr>,
    },
    /// `if cond then a else b`.
    If {
        /// The condition.
        cond: Box<Expr>,
        /// Value when the condition holds.
        then: Box<Expr>,
        /// Value otherwise.
        otherwise: Box<Expr>,
    },
}

/// An expression and the source text it covers.
#[derive(Clone, Debug, PartialEq)]
pub struct Expr {
    /// What it is.
    pub kind: ExprKind,
    /// Where it is, parentheses around it excluded.
    pub span: Span,
}

/// Which energy-like quantity an energy statement defines.
#[derive(Copy, Clone, Debug, PartialEq, Eq, Hash)]
pub enum EnergyKind {
    /// Kinetic energy.
    T,
    /// Potential energy.
    V,
    /// Rayleigh dissipation function.
    D,
    /// Lagrangian.
    L,
    /// Power (generalized forces are its derivatives by the velocities).
    P,
}

impl EnergyKind {
    /// The statement's letter.
    pub fn letter(self) -> &'static str {
        match self {
            EnergyKind::T => "T",
            EnergyKind::V => "V",
            EnergyKind::D => "D",
            EnergyKind::L => "L",
            EnergyKind::P => "P",
        }
    }

    /// The energy kind named by `letter`, if any.
    pub fn from_letter(letter: &str) -> Option<Self> {
        Some(match letter {
            "T" => EnergyKind::T,
            "V" => EnergyKind::V,
            "D" => EnergyKind::D,
            "L" => EnergyKind::L,
            "P" => EnergyKind::P,
            _ => return None,
        })
    }
}

/// One `NAME = VALUE [unit]` of a `param` statement.
#[derive(Clone, Debug, PartialEq)]
pub struct ParamItem {
    /// The parameter.
    pub name: Ident,
    /// Its value (a constant expression).
    pub value: Expr,
    /// The unit text between the brackets, trimmed, and the span of the whole `[...]`.
    pub unit: Option<(String, Span)>,
}

/// One `x = 0` or `x' = 1` of a `coord` statement.
#[derive(Clone, Debug, PartialEq)]
pub struct CoordItem {
    /// The coordinate.
    pub name: Ident,
    /// 0 for the initial position, 1 for the initial velocity (larger is kept for the
    /// elaborator to reject).
    pub primes: u8,
    /// The initial value; `None` for a bare `coord x` (it starts at 0).
    pub value: Option<Expr>,
}

/// One `KEY = VALUE` of a `sim` statement; `method = dopri5` has a `Name` value.
#[derive(Clone, Debug, PartialEq)]
pub struct Setting {
    /// The setting's name.
    pub key: Ident,
    /// Its value.
    pub value: Expr,
}

/// One column of the `output` statement.
#[derive(Clone, Debug, PartialEq)]
pub struct OutputItem {
    /// The column name exactly as written: `q'` for `output q'`, `E` for `E = T + V`.
    pub name: String,
    /// Where the name is written.
    pub name_span: Span,
    /// The value: a `Name` for a bare item, the right-hand side for `NAME = EXPR`.
    pub expr: Expr,
}

/// The shape of a statement.
#[derive(Clone, Debug, PartialEq)]
pub enum StmtKind {
    /// `title "text"`.
    Title(String),
    /// `param a = 1 [unit], b = 2`.
    Param(Vec<ParamItem>),
    /// `coord q = 1, q' = 0`.
    Coord(Vec<CoordItem>),
    /// `let NAME = EXPR`.
    Let {
        /// The defined name.
        name: Ident,
        /// Its definition.
        value: Expr,
    },
    /// `T = ...`, `V = ...`, `D = ...`, `L = ...`, `P = ...`.
    Energy {
        /// Which statement.
        kind: EnergyKind,
        /// The right-hand side.
        value: Expr,
    },
    /// `F(q) = EXPR`.
    Force {
        /// The coordinate the force acts on.
        coord: Ident,
        /// The right-hand side.
        value: Expr,
    },
    /// `sim key = value, ...`.
    Sim(Vec<Setting>),
    /// `output item, ...`.
    Output(Vec<OutputItem>),
}

/// A statement with its spans.
#[derive(Clone, Debug, PartialEq)]
pub struct Stmt {
    /// What it is.
    pub kind: StmtKind,
    /// The whole statement, continuation lines included, comments excluded.
    pub span: Span,
    /// The keyword (`param`, `sim`, ...) or the left-hand side (`T`, `F(q)`).
    pub head_span: Span,
}

/// A parsed model file: its statements in source order.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Module {
    /// The statements that parsed; lines with syntax errors are left out.
    pub stmts: Vec<Stmt>,
}
