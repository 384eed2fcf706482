//! Common-subexpression and dead-code elimination on a [`Program`].

use std::collections::HashMap;

use crate::inst::{CmpOp, Inst, Reg};
use crate::program::Program;

/// A hashable image of an instruction: `Inst` holds an `f64` and so is not `Eq`, and
/// constants must be told apart by their bits (`0.0` vs `-0.0`, NaN payloads).
#[derive(Clone, Copy, PartialEq, Eq, Hash)]
struct Key {
    tag: u8,
    sub: u8,
    a: u64,
    b: u32,
    c: u32,
}

fn discriminant(inst: &Inst) -> u8 {
    match inst {
        Inst::Const(_) => 0,
        Inst::Input(_) => 1,
        Inst::Add(..) => 2,
        Inst::Sub(..) => 3,
        Inst::Mul(..) => 4,
        Inst::Div(..) => 5,
        Inst::Neg(_) => 6,
        Inst::Powi(..) => 7,
        Inst::Powf(..) => 8,
        Inst::Unary(..) => 9,
        Inst::Atan2(..) => 10,
        Inst::Min(..) => 11,
        Inst::Max(..) => 12,
        Inst::Sign(..) => 13,
        Inst::Cmp(..) => 14,
        Inst::And(..) => 15,
        Inst::Or(..) => 16,
        Inst::Not(_) => 17,
        Inst::Select(..) => 18,
    }
}

/// Operand order does not matter for these, so `a+b` and `b+a` share one register.
/// (Only NaN payloads could tell the two orders apart, and those are unspecified.)
fn is_commutative(inst: &Inst) -> bool {
    matches!(
        inst,
        Inst::Add(..)
            | Inst::Mul(..)
            | Inst::Min(..)
            | Inst::Max(..)
            | Inst::And(..)
            | Inst::Or(..)
            | Inst::Cmp(CmpOp::Eq | CmpOp::Ne, ..)
    )
}

fn key(inst: &Inst) -> Key {
    let ops = inst.operands();
    let mut regs = [0u32; 3];
    regs[..ops.as_slice().len()].copy_from_slice(ops.as_slice());
    if is_commutative(inst) && regs[0] > regs[1] {
        regs.swap(0, 1);
    }
    let (sub, a) = match *inst {
        Inst::Const(c) => (0, c.to_bits()),
        Inst::Input(k) => (0, u64::from(k)),
        Inst::Powi(_, n) => (0, u64::from(n as u32) << 32 | u64::from(regs[0])),
        Inst::Unary(f, _) => (f as u8, u64::from(regs[0])),
        Inst::Cmp(op, _, _) => (op as u8, u64::from(regs[0])),
        _ => (0, u64::from(regs[0])),
    };
    Key {
        tag: discriminant(inst),
        sub,
        a,
        b: regs[1],
        c: regs[2],
    }
}

impl Program {
    /// Returns an equivalent program in which identical instructions (after operands are
    /// merged, and with commutative operands put in order) are computed once and
    /// instructions that no output depends on are removed. `n_inputs` is kept.
    ///
    /// The program must be valid (see [`Program::validate`]); an invalid program is
    /// returned unchanged so that the error is reported where it is evaluated.
    pub fn optimize(&self) -> Program {
        if self.validate().is_err() {
            return self.clone();
        }
        // Forward pass: `canon[i]` is the first register computing the same value as `i`.
        let mut canon: Vec<Reg> = Vec::with_capacity(self.insts.len());
        let mut seen: HashMap<Key, Reg> = HashMap::with_capacity(self.insts.len());
        let mut merged: Vec<Inst> = Vec::with_capacity(self.insts.len());
        for (i, inst) in self.insts.iter().enumerate() {
            let inst = inst.map_operands(|r| canon[r as usize]);
            let reg = *seen.entry(key(&inst)).or_insert(i as Reg);
            canon.push(reg);
            merged.push(inst);
        }
        // Backward pass: mark what the outputs need.
        let mut live = vec![false; merged.len()];
        for &r in &self.outputs {
            live[canon[r as usize] as usize] = true;
        }
        for i in (0..merged.len()).rev() {
            if live[i] {
                for &r in merged[i].operands().as_slice() {
                    live[r as usize] = true;
                }
            }
        }
        // Compaction: live registers keep their relative order, so operands stay earlier.
        let mut renumber: Vec<Reg> = vec![Reg::MAX; merged.len()];
        let mut insts = Vec::with_capacity(live.iter().filter(|&&l| l).count());
        for (i, inst) in merged.iter().enumerate() {
            if live[i] {
                renumber[i] = insts.len() as Reg;
                insts.push(inst.map_operands(|r| renumber[r as usize]));
            }
        }
        let outputs = self
            .outputs
            .iter()
            .map(|&r| renumber[canon[r as usize] as usize])
            .collect();
        Program {
            insts,
            n_inputs: self.n_inputs,
            outputs,
        }
    }
}
