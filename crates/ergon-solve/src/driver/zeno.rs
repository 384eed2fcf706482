//! Resets that accumulate: a ball bouncing ever lower resets its velocity at intervals
//! that shrink geometrically, infinitely often before a finite limit time (Zeno
//! behaviour). Integrating on would end only by chattering or by the step limit, long after
//! the model stopped making sense; the run instead ends near the limit with its time.

/// Shrinking intervals in a row (each at most `MAX_RATIO` of the one before, the ratios
/// steady) before the resets count as accumulating.
const STREAK: u32 = 8;
/// An interval at least this close to the one before does not count as shrinking.
const MAX_RATIO: f64 = 0.999;
/// Consecutive ratios may differ by this fraction of the larger (a restitution that
/// depends on the speed changes them slowly).
const RATIO_SPREAD: f64 = 0.1;
/// The run ends when the extrapolated time left before the limit is below this fraction of
/// the run's span: the events are then closer together than anything the run can resolve
/// meaningfully, and the limit is known to about the same fraction.
const REMAINING: f64 = 1e-6;

/// An accumulation found by [`ZenoWatch::reset`].
#[derive(Debug, Clone, Copy)]
pub(super) struct Accumulation {
    /// The extrapolated limit time.
    pub limit: f64,
    /// Resets of the guard so far.
    pub count: u64,
    /// The last ratio of consecutive intervals.
    pub ratio: f64,
}

#[derive(Clone, Copy, Default)]
struct Track {
    last: Option<f64>,
    interval: Option<f64>,
    ratio: Option<f64>,
    streak: u32,
    count: u64,
}

/// Per guard, the times of the resets made at its crossings.
pub(super) struct ZenoWatch {
    tracks: Vec<Track>,
}

impl ZenoWatch {
    pub fn new(n_guards: usize) -> Self {
        ZenoWatch {
            tracks: vec![Track::default(); n_guards],
        }
    }

    /// Records a reset at the crossing of `guard` at time `t`; returns the accumulation when
    /// the resets of this guard have been shrinking geometrically for a while and their
    /// extrapolated limit is closer than `REMAINING·span`.
    pub fn reset(&mut self, guard: usize, t: f64, span: f64) -> Option<Accumulation> {
        let tr = self.tracks.get_mut(guard)?;
        tr.count += 1;
        let dt = t - tr.last.replace(t)?;
        let prev = tr.interval.replace(dt)?;
        let r = if prev > 0.0 { dt / prev } else { f64::NAN };
        let steady = tr
            .ratio
            .is_some_and(|q| (r - q).abs() <= RATIO_SPREAD * r.max(q));
        tr.ratio = Some(r);
        if r > 0.0 && r <= MAX_RATIO && steady {
            tr.streak += 1;
        } else {
            tr.streak = 0;
        }
        // The intervals dt·r, dt·r², ... still to come add up to dt·r/(1 − r).
        let left = dt * r / (1.0 - r);
        (tr.streak >= STREAK && left <= REMAINING * span).then_some(Accumulation {
            limit: t + left,
            count: tr.count,
            ratio: r,
        })
    }
}
