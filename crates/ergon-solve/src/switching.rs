//! Locating the earliest guard crossing inside a step (Illinois regula falsi).

/// Give up refining after this many guard evaluations; the bracket stays valid, only wider.
const MAX_ITER: usize = 400;
/// Every this many iterations, bisect: guarantees progress when several guards compete.
const BISECT_EVERY: usize = 6;

/// The result of a location: every considered guard is >= 0 at `ta`, and `guard` is < 0 at
/// `tb`.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Crossing {
    pub ta: f64,
    pub tb: f64,
    pub guard: usize,
}

#[derive(PartialEq)]
enum Side {
    None,
    Left,
    Right,
}

fn crossing_guard(ga: &[f64], gb: &[f64]) -> Option<usize> {
    ga.iter().zip(gb).position(|(&a, &b)| a >= 0.0 && b < 0.0)
}

/// Narrows the bracket [ta, tb] with guard values `ga`, `gb` (overwritten) until it is at most
/// `tol` wide. `eval(t, g)` fills the guards at t. The `hints` are tried first as candidate
/// times (an earlier, cheaper location). Returns `None` when no guard goes from >= 0 to < 0.
#[allow(clippy::too_many_arguments)]
pub(crate) fn locate<E>(
    mut eval: impl FnMut(f64, &mut [f64]) -> Result<(), E>,
    mut ta: f64,
    mut tb: f64,
    ga: &mut [f64],
    gb: &mut [f64],
    g: &mut [f64],
    tol: f64,
    hints: &[f64],
) -> Result<Option<Crossing>, E> {
    if crossing_guard(ga, gb).is_none() {
        return Ok(None);
    }
    let mut side = Side::None;
    let mut hints = hints.iter();
    for iter in 0..MAX_ITER {
        let width = tb - ta;
        if width <= tol {
            break;
        }
        let tau = if let Some(&h) = hints.next() {
            h
        } else if iter % BISECT_EVERY == BISECT_EVERY - 1 {
            0.5 * (ta + tb)
        } else {
            // The earliest secant root among the crossing guards.
            ga.iter()
                .zip(gb.iter())
                .filter(|(&a, &b)| a >= 0.0 && b < 0.0)
                .map(|(&a, &b)| ta + width * a / (a - b))
                .fold(tb, f64::min)
        };
        // Never evaluate at (or numerically on) an end: a root sitting exactly at ta would
        // otherwise return ta forever. The margin is small because the switch is accepted at
        // tb, and how far tb overshoots the root is what later crossings inherit.
        let margin = 1e-3 * tol.min(width);
        let tau = if tau.is_finite() {
            tau.clamp(ta + margin, tb - margin)
        } else {
            0.5 * (ta + tb)
        };
        eval(tau, g)?;
        let right = ga.iter().zip(g.iter()).any(|(&a, &v)| a >= 0.0 && v < 0.0);
        if right {
            tb = tau;
            gb.copy_from_slice(g);
            if side == Side::Right {
                ga.iter_mut().for_each(|v| *v *= 0.5);
            }
            side = Side::Right;
        } else {
            ta = tau;
            ga.copy_from_slice(g);
            if side == Side::Left {
                gb.iter_mut().for_each(|v| *v *= 0.5);
            }
            side = Side::Left;
        }
    }
    Ok(crossing_guard(ga, gb).map(|guard| Crossing { ta, tb, guard }))
}
