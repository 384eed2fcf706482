//! `ergon run --events FILE.csv` and the per-event counts of `--stats`, on the bouncing
//! ball (its impacts accumulate: exit status 2 with the limit time) and on the stick-slip
//! belt (exit 0).

mod common;

use common::{ergon, scratch, stderr};

#[test]
fn the_event_log_lists_every_impact_and_stats_count_them() {
    let dir = scratch("events");
    let log = dir.join("impacts.csv");
    let o = ergon(&[
        "run",
        "models/bouncing_ball.erg",
        "-q",
        "--stats",
        "--events",
        log.to_str().unwrap(),
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("accumulate"), "{err}");
    assert!(err.contains("before t = 4.06371"), "{err}");
    let text = std::fs::read_to_string(&log).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,event,line,action,values"));
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() >= 50, "{} impacts", rows.len());
    for r in &rows {
        assert_eq!(r[1], "y < 0");
        assert_eq!(r[2], "12", "the line of the `when`");
        assert_eq!(r[3], "set");
        assert!(r[4].starts_with("y'="), "{r:?}");
    }
    let t1: f64 = rows[0][0].parse().unwrap();
    assert!(
        (t1 - (2.0f64 / 9.81).sqrt()).abs() < 1e-9,
        "first impact at {t1}"
    );
    let count = format!("event `y < 0` (line 12): {} times", rows.len());
    assert!(err.contains(&count), "{err}");
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_run_that_succeeds_writes_its_event_log_too() {
    let dir = scratch("events-ok");
    let log = dir.join("belt.csv");
    let o = ergon(&[
        "run",
        "models/belt_stick_slip.erg",
        "-q",
        "--events",
        log.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(&log).unwrap();
    // Carried by the belt at the start and each time it is caught again (every 6.4 s).
    let rows: Vec<&str> = text.lines().skip(1).collect();
    assert_eq!(rows.len(), 4, "{text}");
    assert!(rows.iter().all(|r| r.contains(",warn,")), "{text}");
    let _ = std::fs::remove_dir_all(&dir);
}
