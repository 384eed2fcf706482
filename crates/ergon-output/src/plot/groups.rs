//! Curves grouped into panels by scale, so that a stroke in inches is not drawn flat on the
//! axis of a pressure in thousands of psi. (Once outputs carry units, the unit is the first
//! key and the scale the second: `group_by_scale` is then applied within each unit.)

use super::axis::plottable;
use crate::Table;

/// Curves whose swings differ by less than this factor share a panel.
const SPREAD: f64 = 10.0;

/// `columns` of `table` in groups of similar swing (max − min over the rows, or the size of
/// the value for a constant), at most `max_panels` groups: each group's swings lie within a
/// factor of 10 where the panel count allows, the closest groups merged when it does not.
/// Groups are ordered by their first column, and columns keep their order within a group.
pub fn group_by_scale(table: &Table, columns: &[usize], max_panels: usize) -> Vec<Vec<usize>> {
    let swing = |c: usize| {
        let (lo, hi) = table
            .rows
            .iter()
            .filter_map(|r| r.get(c).copied())
            .filter(|&v| plottable(v, false))
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
                (lo.min(v), hi.max(v))
            });
        let s = if lo > hi {
            0.0
        } else if hi - lo > 1e-12 * lo.abs().max(hi.abs()) {
            hi - lo
        } else {
            hi.abs()
        };
        if s > 0.0 {
            s.log10()
        } else {
            f64::NEG_INFINITY
        }
    };
    let mut order: Vec<(f64, usize)> = columns.iter().map(|&c| (swing(c), c)).collect();
    order.sort_by(|a, b| a.0.total_cmp(&b.0));
    // Clusters along the sorted log swings: a new one where the spread would pass 10.
    let mut clusters: Vec<Vec<(f64, usize)>> = Vec::new();
    for item in order {
        match clusters.last_mut() {
            Some(last) if item.0 - last[0].0 <= SPREAD.log10() || item.0 == last[0].0 => {
                last.push(item)
            }
            _ => clusters.push(vec![item]),
        }
    }
    // Columns that never change add nothing to read: they join the smallest real swing.
    if clusters.len() > 1 && clusters[0][0].0 == f64::NEG_INFINITY {
        let zeros = clusters.remove(0);
        clusters[0].splice(0..0, zeros);
    }
    while clusters.len() > max_panels.max(1) {
        // Merge the neighbours whose swings are closest.
        let k = (0..clusters.len() - 1)
            .min_by(|&a, &b| {
                let gap = |i: usize| clusters[i + 1][0].0 - clusters[i][clusters[i].len() - 1].0;
                gap(a).total_cmp(&gap(b))
            })
            .unwrap_or(0);
        let next = clusters.remove(k + 1);
        clusters[k].extend(next);
    }
    let mut groups: Vec<Vec<usize>> = clusters
        .into_iter()
        .map(|c| {
            let mut cols: Vec<usize> = c.into_iter().map(|(_, c)| c).collect();
            cols.sort_by_key(|c| columns.iter().position(|x| x == c));
            cols
        })
        .collect();
    groups.sort_by_key(|g| columns.iter().position(|x| *x == g[0]));
    groups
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
