//! Values of expressions during elaboration: scalars, and arrays of scalars (vectors,
//! matrices, families) that expand to one DAG expression per element.
//!
//! An array is a row-major list of `ExprId`s with an index range per dimension, so a
//! family `x[0..4]` keeps its own subscripts while a literal `[a, b, c]` counts from 1.
//! Every operation builds its elements through the pool, so a subexpression shared by
//! several elements (a rotation matrix entry, say) is one node.

use ergon_sym::{ExprId, Pool};

/// A scalar (no dimensions) or an array of scalars.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Val {
    /// Inclusive index range of each dimension; empty for a scalar.
    pub dims: Vec<(i64, i64)>,
    /// The elements in row-major order (one for a scalar).
    pub elems: Vec<ExprId>,
}

/// The number of elements of a range (0 when it is empty).
pub(crate) fn range_len(r: (i64, i64)) -> usize {
    usize::try_from(r.1 - r.0 + 1).unwrap_or(0)
}

impl Val {
    /// A scalar.
    pub fn scalar(e: ExprId) -> Val {
        Val {
            dims: Vec::new(),
            elems: vec![e],
        }
    }

    /// A vector indexed from 1.
    pub fn vector(elems: Vec<ExprId>) -> Val {
        Val {
            dims: vec![(1, elems.len() as i64)],
            elems,
        }
    }

    /// A `rows`×`cols` matrix indexed from 1, from row-major elements.
    pub fn matrix(rows: usize, cols: usize, elems: Vec<ExprId>) -> Val {
        debug_assert_eq!(rows * cols, elems.len());
        Val {
            dims: vec![(1, rows as i64), (1, cols as i64)],
            elems,
        }
    }

    /// The scalar, if this is one.
    pub fn as_scalar(&self) -> Option<ExprId> {
        self.dims.is_empty().then(|| self.elems[0])
    }

    /// Lengths of the dimensions.
    pub fn lens(&self) -> Vec<usize> {
        self.dims.iter().map(|&r| range_len(r)).collect()
    }

    /// `element i` of a vector, counting from 0.
    pub fn at(&self, i: usize) -> ExprId {
        self.elems[i]
    }

    /// Element `(i, j)` of a matrix, counting from 0.
    pub fn at2(&self, i: usize, j: usize) -> ExprId {
        self.elems[i * range_len(self.dims[1]) + j]
    }

    /// The same shape with every element mapped.
    pub fn map(&self, mut f: impl FnMut(ExprId) -> ExprId) -> Val {
        Val {
            dims: self.dims.clone(),
            elems: self.elems.iter().map(|&e| f(e)).collect(),
        }
    }

    /// The shape in words, for messages: "a scalar", "a 3-vector", "a 3x3 matrix",
    /// "an array of 2x3x3".
    pub fn shape_text(&self) -> String {
        shape_text(&self.lens())
    }
}

/// The shape of an array of these lengths, in words.
pub(crate) fn shape_text(lens: &[usize]) -> String {
    match lens {
        [] => "a scalar".to_string(),
        [n] => format!("a vector of {n}"),
        [r, c] => format!("a {r}x{c} matrix"),
        _ => {
            let l: Vec<String> = lens.iter().map(|n| n.to_string()).collect();
            format!("an array of {}", l.join("x"))
        }
    }
}

/// Matrix product of `a` (r×k) and `b` (k×c), both row-major.
pub(crate) fn matmul(pool: &mut Pool, a: &Val, b: &Val) -> Val {
    let (r, k, c) = (
        range_len(a.dims[0]),
        range_len(a.dims[1]),
        range_len(b.dims[1]),
    );
    let mut elems = Vec::with_capacity(r * c);
    for i in 0..r {
        for j in 0..c {
            let terms: Vec<ExprId> = (0..k)
                .map(|m| {
                    let (x, y) = (a.at2(i, m), b.at2(m, j));
                    pool.mul(x, y)
                })
                .collect();
            elems.push(pool.sum(&terms));
        }
    }
    Val::matrix(r, c, elems)
}

/// Matrix (r×k) times vector (k).
pub(crate) fn matvec(pool: &mut Pool, a: &Val, v: &Val) -> Val {
    let (r, k) = (range_len(a.dims[0]), range_len(a.dims[1]));
    let elems = (0..r)
        .map(|i| {
            let terms: Vec<ExprId> = (0..k)
                .map(|m| {
                    let (x, y) = (a.at2(i, m), v.at(m));
                    pool.mul(x, y)
                })
                .collect();
            pool.sum(&terms)
        })
        .collect();
    Val::vector(elems)
}

/// Dot product of two vectors of the same length.
pub(crate) fn dot(pool: &mut Pool, a: &Val, b: &Val) -> ExprId {
    let terms: Vec<ExprId> = a
        .elems
        .iter()
        .zip(&b.elems)
        .map(|(&x, &y)| pool.mul(x, y))
        .collect();
    pool.sum(&terms)
}

/// Cross product of two 3-vectors.
pub(crate) fn cross(pool: &mut Pool, a: &Val, b: &Val) -> Val {
    let mut comp = |i: usize, j: usize| {
        let p = pool.mul(a.at(i), b.at(j));
        let q = pool.mul(a.at(j), b.at(i));
        pool.sub(p, q)
    };
    let x = comp(1, 2);
    let y = comp(2, 0);
    let z = comp(0, 1);
    Val::vector(vec![x, y, z])
}

/// The skew-symmetric matrix of a 3-vector: `skew(a)*b == cross(a, b)`.
pub(crate) fn skew(pool: &mut Pool, v: &Val) -> Val {
    let zero = pool.zero();
    let (x, y, z) = (v.at(0), v.at(1), v.at(2));
    let (nx, ny, nz) = (pool.neg(x), pool.neg(y), pool.neg(z));
    Val::matrix(3, 3, vec![zero, nz, y, z, zero, nx, ny, x, zero])
}

/// Transpose of a matrix (a vector is returned unchanged).
pub(crate) fn transpose(a: &Val) -> Val {
    if a.dims.len() != 2 {
        return a.clone();
    }
    let (r, c) = (range_len(a.dims[0]), range_len(a.dims[1]));
    let mut elems = Vec::with_capacity(r * c);
    for j in 0..c {
        for i in 0..r {
            elems.push(a.at2(i, j));
        }
    }
    Val {
        dims: vec![a.dims[1], a.dims[0]],
        elems,
    }
}

/// The elementary rotation about axis `axis` (0 = x, 1 = y, 2 = z) by `angle`: the active
/// rotation matrix, which maps body components to reference components.
pub(crate) fn rot_axis(pool: &mut Pool, axis: usize, angle: ExprId) -> Val {
    let c = pool.cos(angle);
    let s = pool.sin(angle);
    let ns = pool.neg(s);
    let (o, z) = (pool.one(), pool.zero());
    let elems = match axis {
        0 => vec![o, z, z, z, c, ns, z, s, c],
        1 => vec![c, z, s, z, o, z, ns, z, c],
        _ => vec![c, ns, z, s, c, z, z, z, o],
    };
    Val::matrix(3, 3, elems)
}

/// The axes of a rotation sequence written `"zyx"`, `"ZYX"` or `"321"`: three axes, no two
/// consecutive ones equal (the twelve Euler and Tait–Bryan sequences).
pub(crate) fn sequence_axes(seq: &str) -> Option<[usize; 3]> {
    let axes: Vec<usize> = seq
        .chars()
        .map(|c| match c.to_ascii_lowercase() {
            'x' | '1' => Some(0),
            'y' | '2' => Some(1),
            'z' | '3' => Some(2),
            _ => None,
        })
        .collect::<Option<_>>()?;
    let [a, b, c] = <[usize; 3]>::try_from(axes).ok()?;
    (a != b && b != c).then_some([a, b, c])
}

/// `R_a(a1)·R_b(a2)·R_c(a3)` for the sequence `axes`.
pub(crate) fn rot_sequence(pool: &mut Pool, axes: [usize; 3], angles: [ExprId; 3]) -> Val {
    let r1 = rot_axis(pool, axes[0], angles[0]);
    let r2 = rot_axis(pool, axes[1], angles[1]);
    let r3 = rot_axis(pool, axes[2], angles[2]);
    let r12 = matmul(pool, &r1, &r2);
    matmul(pool, &r12, &r3)
}
