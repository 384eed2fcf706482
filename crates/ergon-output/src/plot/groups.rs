//! Curves grouped into panels by scale, so that a stroke in inches is not drawn flat on the
//! axis of a pressure in thousands of psi, nor a small motion about a large level flat at the
//! top of a panel of curves about zero. (Once outputs carry units, the unit is the first
//! key and the scale the second: `group_by_scale` is then applied within each unit.)

use super::axis::plottable;
use crate::Table;

/// A panel's range is at most this many times the swing of each of its curves.
const SPREAD: f64 = 5.0;

/// `columns` of `table` in groups that can share a y axis, at most `max_panels` of them: a
/// curve joins a group when the group's whole range (levels included) stays within 5 times
/// the smallest swing (max − min) of its curves, so that every curve's motion fills at least a
/// fifth of its panel; the closest groups are merged when there are too many. Constant curves
/// join any group whose range they do not widen past that. Groups are ordered by their first
/// column, and columns keep their order within a group.
pub fn group_by_scale(table: &Table, columns: &[usize], max_panels: usize) -> Vec<Vec<usize>> {
    let mut curves: Vec<Group> = columns.iter().map(|&c| Group::of(table, c)).collect();
    // Largest swings first: the groups form around them, smaller ones join where they can.
    curves.sort_by(|a, b| b.swing.total_cmp(&a.swing));
    let mut groups: Vec<Group> = Vec::new();
    for curve in curves {
        let best = groups
            .iter()
            .enumerate()
            .map(|(k, g)| (k, g.merged(&curve).cost()))
            .filter(|&(_, cost)| cost <= SPREAD)
            .min_by(|a, b| a.1.total_cmp(&b.1));
        match best {
            Some((k, _)) => groups[k] = groups[k].merged(&curve),
            None => groups.push(curve),
        }
    }
    while groups.len() > max_panels.max(1) {
        let mut best = (0, 1, f64::INFINITY);
        for a in 0..groups.len() {
            for b in a + 1..groups.len() {
                let cost = groups[a].merged(&groups[b]).cost();
                if cost < best.2 {
                    best = (a, b, cost);
                }
            }
        }
        let other = groups.remove(best.1);
        groups[best.0] = groups[best.0].merged(&other);
    }
    let position = |c: &usize| columns.iter().position(|x| x == c);
    let mut out: Vec<Vec<usize>> = groups
        .into_iter()
        .map(|mut g| {
            g.columns.sort_by_key(position);
            g.columns
        })
        .collect();
    out.sort_by_key(|g| position(&g[0]));
    out
}

/// Curves that share a panel, with their common range and smallest swing.
#[derive(Clone, Debug)]
struct Group {
    columns: Vec<usize>,
    lo: f64,
    hi: f64,
    /// The smallest swing of a curve that is not constant (infinite if all are).
    swing: f64,
}

impl Group {
    fn of(table: &Table, c: usize) -> Group {
        let (lo, hi) = table
            .rows
            .iter()
            .filter_map(|r| r.get(c).copied())
            .filter(|&v| plottable(v, false))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let swing = if lo < hi && hi - lo > 1e-12 * lo.abs().max(hi.abs()) {
            hi - lo
        } else {
            f64::INFINITY
        };
        Group {
            columns: vec![c],
            lo,
            hi,
            swing,
        }
    }

    fn merged(&self, other: &Group) -> Group {
        let mut columns = self.columns.clone();
        columns.extend(&other.columns);
        Group {
            columns,
            lo: self.lo.min(other.lo),
            hi: self.hi.max(other.hi),
            swing: self.swing.min(other.swing),
        }
    }

    /// How many times its smallest swing the panel's range is (1 for one curve).
    fn cost(&self) -> f64 {
        if self.swing.is_infinite() {
            // Only constants (or nothing drawable): one panel shows them all.
            return 1.0;
        }
        if self.lo > self.hi {
            return 1.0;
        }
        (self.hi - self.lo) / self.swing
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stroke_pressures_and_rates_get_panels_of_their_own() {
        let mut t = Table::new("servo", ["t", "s", "P1", "P2", "P1'"]);
        for i in 0..50 {
            let x = f64::from(i) / 10.0;
            t.push(&[
                x,
                0.5 * x.sin(),
                1000.0 + 800.0 * x,
                3000.0 - 900.0 * x,
                2e4 * x.cos(),
            ]);
        }
        let g = group_by_scale(&t, &[1, 2, 3, 4], 6);
        assert_eq!(g, vec![vec![1], vec![2, 3], vec![4]]);
        // A stroke about 20 with a swing of 0.5 is not put with an error about 0.
        let mut u = Table::new("servo", ["t", "s", "e"]);
        for i in 0..50 {
            let x = f64::from(i) / 10.0;
            u.push(&[x, 20.0 + 0.25 * x.sin(), 0.4 * x.cos()]);
        }
        assert_eq!(group_by_scale(&u, &[1, 2], 6), vec![vec![1], vec![2]]);
        let two = group_by_scale(&t, &[1, 2, 3, 4], 2);
        assert_eq!(two.len(), 2);
        assert_eq!(two.iter().map(Vec::len).sum::<usize>(), 4);
    }

    #[test]
    fn a_conserved_energy_is_not_squeezed_with_the_angles() {
        let mut t = Table::new("pendulum", ["t", "th1", "th2", "E"]);
        for i in 0..50 {
            let x = f64::from(i) / 10.0;
            t.push(&[x, 2.0 * x.sin(), 1.5 * x.cos(), -26.6 + 1e-7 * x]);
        }
        assert_eq!(group_by_scale(&t, &[1, 2, 3], 6), vec![vec![1, 2], vec![3]]);
    }
}
