//! Rewrites that make a program cheaper to evaluate at the price of rounding differences.
//!
//! [`Program::optimize`] keeps every output bit for bit; [`Program::reduce_cost`] may change
//! the last bits of an output (each rewrite is an identity of real arithmetic) when that lowers
//! the estimated cost:
//!
//! - the trigonometric addition theorem: a model written in relative angles evaluates
//!   `sin(a - b)` and `cos(a - b)` for every pair of angles, `n²` libm calls, where `sin a`,
//!   `cos a` of each angle and the addition formulas need `2n` calls and four multiplications
//!   per pair. A rewrite is made only where the cost model says it pays, so a lone
//!   `sin(a - b)` is left alone;
//! - shared reciprocals: `k ≥ 2` divisions by one denominator become one division `1/d` and
//!   `k` multiplications (a division costs several multiplications; the geometry of a model
//!   divides by the same lengths and norms again and again).

use crate::inst::{Inst, Reg, UnaryFn};
use crate::program::Program;
use crate::semantics;

/// Estimated cost of one libm `sin` or `cos` call, in units of one arithmetic instruction
/// (an add or a multiply). glibc's `sin` takes 15–25 ns for ordinary arguments, against well
/// under 1 ns of throughput for a multiply; 12 keeps the estimate conservative, so a rewrite
/// is made only when it saves a clear margin.
const TRIG_CALL_COST: i64 = 12;
/// Arithmetic instructions of one addition formula: two products and a sum.
const FORMULA_COST: i64 = 3;

/// How the argument of a `sin`/`cos` decomposes.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Split {
    /// `a + b` (`negate = false`) or `a - b` (`negate = true`).
    Sum {
        a: Operand,
        b: Operand,
        negate: bool,
    },
    /// `-a`: `sin(-a) = -sin a`, `cos(-a) = cos a` (exact).
    Neg(Reg),
}

/// One operand of a sum: a register whose sine and cosine are computed (or derived), or a
/// constant whose sine and cosine are folded now.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Operand {
    Reg(Reg),
    Const(f64),
}

/// The `sin` and `cos` instructions present on one argument register.
#[derive(Clone, Copy, Default)]
struct TrigUse {
    sin: bool,
    cos: bool,
}

impl TrigUse {
    fn calls(self) -> i64 {
        i64::from(self.sin) + i64::from(self.cos)
    }
}

impl Program {
    /// Returns an equivalent program, up to rounding, that is estimated to be cheaper: the
    /// trigonometric addition theorem replaces `sin`/`cos` of `a ± b` (and of `-a`) by
    /// products of the sines and cosines of `a` and `b` where those are shared widely enough
    /// to save libm calls. Then [`optimize`](Program::optimize) merges what became equal.
    ///
    /// The outputs may differ from those of `self` in the last bits (`sin a·cos b − cos a·sin b`
    /// is not rounded like `sin(a − b)`); its absolute error stays within a few units of
    /// `2⁻⁵³` per rewrite. An invalid program is returned unchanged.
    pub fn reduce_cost(&self) -> Program {
        let p = self.optimize();
        if p.validate().is_err() {
            return p;
        }
        let plan = TrigPlan::new(&p);
        let p = if plan.accepted.iter().any(|&a| a) {
            plan.rewrite(&p).optimize()
        } else {
            p
        };
        share_reciprocals(&p)
    }
}

/// `a/d` for a denominator `d` of two or more divisions becomes `a·(1/d)`, with `1/d` computed
/// once (where the first of them was). `1/d` itself is the reciprocal, not a product.
fn share_reciprocals(p: &Program) -> Program {
    let mut uses = vec![0u32; p.insts.len()];
    for inst in &p.insts {
        if let Inst::Div(_, d) = *inst {
            uses[d as usize] += 1;
        }
    }
    if uses.iter().all(|&u| u < 2) {
        return p.clone();
    }
    let is_one = |r: Reg| matches!(p.insts[r as usize], Inst::Const(c) if c == 1.0);
    let mut insts = Vec::with_capacity(p.insts.len() + 16);
    let mut map: Vec<Reg> = Vec::with_capacity(p.insts.len());
    let mut recip: Vec<Option<Reg>> = vec![None; p.insts.len()];
    let mut one: Option<Reg> = None;
    for inst in &p.insts {
        let new = match *inst {
            Inst::Div(a, d) if uses[d as usize] >= 2 => {
                let r = match recip[d as usize] {
                    Some(r) => r,
                    None => {
                        let c1 = *one.get_or_insert_with(|| {
                            insts.push(Inst::Const(1.0));
                            (insts.len() - 1) as Reg
                        });
                        insts.push(Inst::Div(c1, map[d as usize]));
                        let r = (insts.len() - 1) as Reg;
                        recip[d as usize] = Some(r);
                        r
                    }
                };
                if is_one(a) {
                    map.push(r);
                    continue;
                }
                insts.push(Inst::Mul(map[a as usize], r));
                (insts.len() - 1) as Reg
            }
            _ => {
                insts.push(inst.map_operands(|r| map[r as usize]));
                (insts.len() - 1) as Reg
            }
        };
        map.push(new);
    }
    Program {
        outputs: p.outputs.iter().map(|&r| map[r as usize]).collect(),
        insts,
        n_inputs: p.n_inputs,
    }
    .optimize()
}

/// Which trigonometric arguments are rewritten.
struct TrigPlan {
    /// For each register: the `sin`/`cos` instructions of it in the program.
    uses: Vec<TrigUse>,
    /// For each register: its decomposition, if it has one and has a `sin` or `cos`.
    split: Vec<Option<Split>>,
    /// For each register: whether its `sin`/`cos` are rewritten.
    accepted: Vec<bool>,
}

impl TrigPlan {
    fn new(p: &Program) -> TrigPlan {
        let len = p.insts.len();
        let mut uses = vec![TrigUse::default(); len];
        for inst in &p.insts {
            match *inst {
                Inst::Unary(UnaryFn::Sin, r) => uses[r as usize].sin = true,
                Inst::Unary(UnaryFn::Cos, r) => uses[r as usize].cos = true,
                _ => {}
            }
        }
        let operand = |r: Reg| match p.insts[r as usize] {
            Inst::Const(c) => Operand::Const(c),
            _ => Operand::Reg(r),
        };
        let split: Vec<Option<Split>> = (0..len)
            .map(|r| {
                if uses[r].calls() == 0 {
                    return None;
                }
                match p.insts[r] {
                    Inst::Add(a, b) => Some(Split::Sum {
                        a: operand(a),
                        b: operand(b),
                        negate: false,
                    }),
                    Inst::Sub(a, b) => Some(Split::Sum {
                        a: operand(a),
                        b: operand(b),
                        negate: true,
                    }),
                    Inst::Neg(a) => Some(Split::Neg(a)),
                    _ => None,
                }
            })
            .collect();
        let mut plan = TrigPlan {
            accepted: split.iter().map(Option::is_some).collect(),
            uses,
            split,
        };
        plan.prune();
        plan
    }

    /// The registers whose sine and cosine an accepted rewrite of `r` reads.
    fn bases(&self, r: usize) -> Vec<usize> {
        let mut out = Vec::with_capacity(2);
        match self.split[r] {
            Some(Split::Sum { a, b, .. }) => {
                for o in [a, b] {
                    if let Operand::Reg(x) = o {
                        if !out.contains(&(x as usize)) {
                            out.push(x as usize);
                        }
                    }
                }
            }
            Some(Split::Neg(a)) => out.push(a as usize),
            None => {}
        }
        out
    }

    /// Drops rewrites that do not pay until every remaining one does (a greedy descent on
    /// the estimated cost, which only decreases, so it ends).
    ///
    /// Cost: a register read as a base needs both its sine and cosine (two libm calls, or
    /// two formulas when it is itself rewritten); a rewritten register costs a formula per
    /// function it provides; anything else costs its libm calls.
    fn prune(&mut self) {
        let len = self.split.len();
        let mut users = vec![0u32; len];
        for r in 0..len {
            if self.accepted[r] {
                for b in self.bases(r) {
                    users[b] += 1;
                }
            }
        }
        let mut changed = true;
        while changed {
            changed = false;
            for r in 0..len {
                if !self.accepted[r] {
                    continue;
                }
                let provided = if users[r] > 0 {
                    2
                } else {
                    self.uses[r].calls()
                };
                // Removing r: its functions come from libm again instead of formulas...
                let mut delta = provided * TRIG_CALL_COST - provided * self.formula_cost(r);
                // ...and a base that only r read needs only its own functions again.
                for b in self.bases(r) {
                    if users[b] == 1 {
                        let saved = 2 - self.uses[b].calls();
                        delta -= saved
                            * if self.accepted[b] {
                                self.formula_cost(b)
                            } else {
                                TRIG_CALL_COST
                            };
                    }
                }
                if delta <= 0 {
                    self.accepted[r] = false;
                    for b in self.bases(r) {
                        users[b] -= 1;
                    }
                    changed = true;
                }
            }
        }
    }

    /// Arithmetic instructions of one function of `r` by its rewrite.
    fn formula_cost(&self, r: usize) -> i64 {
        match self.split[r] {
            Some(Split::Sum { .. }) => FORMULA_COST,
            // A negation, or nothing at all for the cosine.
            Some(Split::Neg(_)) => 1,
            None => 0,
        }
    }

    /// The program with the accepted `sin`/`cos` instructions replaced by their formulas.
    /// New instructions are placed where the replaced one was, so operands stay earlier;
    /// duplicates of existing `sin`/`cos` of a base are left to [`Program::optimize`].
    fn rewrite(&self, p: &Program) -> Program {
        let mut w = Writer {
            plan: self,
            insts: Vec::with_capacity(p.insts.len() * 2),
            map: Vec::with_capacity(p.insts.len()),
            trig: vec![[None; 2]; p.insts.len()],
        };
        for inst in &p.insts {
            let new = match *inst {
                Inst::Unary(f @ (UnaryFn::Sin | UnaryFn::Cos), r) if self.accepted[r as usize] => {
                    w.trig_of(r, f == UnaryFn::Sin)
                }
                _ => {
                    let inst = inst.map_operands(|r| w.map[r as usize]);
                    w.push(inst)
                }
            };
            w.map.push(new);
        }
        Program {
            outputs: p.outputs.iter().map(|&r| w.map[r as usize]).collect(),
            insts: w.insts,
            n_inputs: p.n_inputs,
        }
    }
}

/// The rewritten program under construction.
struct Writer<'a> {
    plan: &'a TrigPlan,
    insts: Vec<Inst>,
    /// Old register to new register, for the instructions copied so far.
    map: Vec<Reg>,
    /// For each old argument register: the new registers holding its `[sin, cos]`.
    trig: Vec<[Option<Reg>; 2]>,
}

impl Writer<'_> {
    fn push(&mut self, inst: Inst) -> Reg {
        self.insts.push(inst);
        (self.insts.len() - 1) as Reg
    }

    /// The new register of `sin(old r)` (or `cos`), made by formula if `r` is accepted and
    /// by a libm instruction otherwise.
    fn trig_of(&mut self, r: Reg, sin: bool) -> Reg {
        let slot = usize::from(!sin);
        if let Some(x) = self.trig[r as usize][slot] {
            return x;
        }
        let x = if self.plan.accepted[r as usize] {
            match self.plan.split[r as usize] {
                Some(Split::Sum { a, b, negate }) => self.addition(a, b, negate, sin),
                Some(Split::Neg(a)) => {
                    let v = self.trig_of(a, sin);
                    if sin {
                        self.push(Inst::Neg(v))
                    } else {
                        v
                    }
                }
                None => unreachable!("only split registers are accepted"),
            }
        } else {
            let f = if sin { UnaryFn::Sin } else { UnaryFn::Cos };
            let arg = self.map[r as usize];
            self.push(Inst::Unary(f, arg))
        };
        self.trig[r as usize][slot] = Some(x);
        x
    }

    fn operand_trig(&mut self, o: Operand, sin: bool) -> Reg {
        match o {
            Operand::Reg(r) => self.trig_of(r, sin),
            Operand::Const(c) => {
                let f = if sin { UnaryFn::Sin } else { UnaryFn::Cos };
                self.push(Inst::Const(semantics::unary(f, c)))
            }
        }
    }

    /// `sin(a ± b) = sin a cos b ± cos a sin b`, `cos(a ± b) = cos a cos b ∓ sin a sin b`.
    fn addition(&mut self, a: Operand, b: Operand, negate: bool, sin: bool) -> Reg {
        let (sa, ca) = (self.operand_trig(a, true), self.operand_trig(a, false));
        let (sb, cb) = (self.operand_trig(b, true), self.operand_trig(b, false));
        let (x, y) = if sin {
            (self.push(Inst::Mul(sa, cb)), self.push(Inst::Mul(ca, sb)))
        } else {
            (self.push(Inst::Mul(ca, cb)), self.push(Inst::Mul(sa, sb)))
        };
        // sin: + for a sum; cos: - for a sum.
        if negate != sin {
            self.push(Inst::Add(x, y))
        } else {
            self.push(Inst::Sub(x, y))
        }
    }
}
