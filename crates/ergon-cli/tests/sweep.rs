//! `ergon sweep` end to end: the files it writes, what they hold, and its exit codes.

mod common;

use std::path::Path;

use common::{ergon, scratch, stderr};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn lines(path: &Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
        .lines()
        .map(String::from)
        .collect()
}

const DRIVEN: &str = r#"title "Driven mass-spring-damper"
param m = 1, k = 4, c = 0.8, F0 = 2, w = 1
coord x = 0, x' = 0
T = 1/2*m*x'^2
V = 1/2*k*x^2
D = 1/2*c*x'^2
F(x) = F0*sin(w*t)
sim stop = 60, print = 0.02, rtol = 1e-10, atol = 1e-12
output x, x'
"#;

#[test]
fn frequency_sweep_writes_every_file() {
    let dir = scratch("freq");
    let model = dir.join("driven.erg");
    std::fs::write(&model, DRIVEN).unwrap();
    let out = dir.join("out");
    let o = ergon(&[
        "sweep",
        s(&model),
        "--param",
        "w=0.5:8:5:log",
        "--param",
        "c=0.4,0.8",
        "-o",
        s(&out),
        "--response",
        "x",
        "--input",
        "F0*sin(w*t)",
        "--omega",
        "w",
        "-j",
        "2",
    ]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("10 cases in ") && err.contains(" s: 10 ok, 0 failed; files in `"),
        "{err}"
    );
    for n in 1..=10 {
        assert!(out.join(format!("case_{n:03}.csv")).is_file(), "case {n}");
    }
    // A case's CSV is what `ergon run -o` writes for the same values.
    let single = dir.join("single.csv");
    let r = ergon(&[
        "run",
        s(&model),
        "-q",
        "--set",
        "w=2",
        "--set",
        "c=0.8",
        "-o",
        s(&single),
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    assert_eq!(lines(&out.join("case_006.csv")), lines(&single));

    let summary = lines(&out.join("summary.csv"));
    assert_eq!(
        summary[0],
        "case,w,c,status,message,wall_s,steps,rhs_evals,t_end,x,x'"
    );
    assert_eq!(summary.len(), 11);
    let row6: Vec<&str> = summary[6].split(',').collect();
    assert_eq!(&row6[..5], ["6", "2.0", "0.8", "ok", ""]);
    assert_eq!(row6[8], "60.0");
    let last_x: f64 = row6[9].parse().unwrap();
    let single_rows = lines(&single);
    let single_last: f64 = single_rows
        .last()
        .unwrap()
        .split(',')
        .nth(1)
        .unwrap()
        .parse()
        .unwrap();
    assert_eq!(last_x, single_last);

    let fr = lines(&out.join("frequency_response.csv"));
    assert_eq!(
        fr[0],
        "case,omega_rad_s,freq_hz,amplitude_ratio,phase_deg,phase_unwrapped_deg"
    );
    assert_eq!(fr.len(), 11);
    for line in &fr[1..] {
        let v: Vec<f64> = line.split(',').map(|x| x.parse().unwrap()).collect();
        let case = v[0] as usize;
        let (w, c) = (v[1], if case % 2 == 1 { 0.4 } else { 0.8 });
        assert!((v[2] - w / std::f64::consts::TAU).abs() < 1e-15);
        let re = 4.0 - w * w;
        let ratio = 1.0 / (re * re + (c * w).powi(2)).sqrt();
        let phase = -(c * w).atan2(re).to_degrees();
        assert!(
            (v[3] / ratio - 1.0).abs() < 1e-3,
            "case {case}: {} vs {ratio}",
            v[3]
        );
        assert!(
            (v[4] - phase).abs() < 1e-3,
            "case {case}: {} vs {phase}",
            v[4]
        );
    }
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.starts_with("  case    omega_rad_s        freq_hz  amplitude_ratio  phase_deg\n"),
        "{stdout}"
    );
    assert_eq!(stdout.lines().count(), 11);
    let png = std::fs::read(out.join("bode.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn a_failed_case_is_reported_and_the_others_go_on() {
    let dir = scratch("fail");
    let model = dir.join("cubic.erg");
    // x'' = a·x³ from x = 1 escapes to infinity at t ≈ 1.854 for a = 1.
    std::fs::write(
        &model,
        "param a = -1\ncoord x = 1, x' = 0\nT = 1/2*x'^2\nF(x) = a*x^3\nsim stop = 5, print = 0.1\noutput x\n",
    )
    .unwrap();
    let out = dir.join("out");
    let o = ergon(&["sweep", s(&model), "--param", "a=-1,1,-2", "-o", s(&out)]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(err.contains("case 2 (a=1): failed: "), "{err}");
    assert!(
        err.contains(": 2 ok, 1 failed (case 2); files in `"),
        "{err}"
    );
    let c2 = lines(&out.join("case_002.csv"));
    assert_eq!(c2[0], "t,x");
    assert!(c2.last().unwrap().starts_with("# incomplete: "), "{c2:?}");
    assert_eq!(c2.len(), 1 + 19 + 1, "rows up to t = 1.8, then the marker");
    let c3 = lines(&out.join("case_003.csv"));
    assert_eq!(c3.len(), 1 + 51);
    let summary = lines(&out.join("summary.csv"));
    assert!(summary[2].starts_with("2,1.0,failed,"), "{}", summary[2]);
    assert!(summary[3].starts_with("3,-2.0,ok,,"), "{}", summary[3]);
}

#[test]
fn a_deck_sweeps_with_its_print_list_as_header() {
    let dir = scratch("deck");
    let out = dir.join("out");
    let o = ergon(&[
        "sweep",
        "tests/decks/thesis2.deck",
        "--param",
        "C1=0.23,0.5",
        "-o",
        s(&out),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let single = dir.join("single.csv");
    let r = ergon(&[
        "run",
        "tests/decks/thesis2.deck",
        "-q",
        "--set",
        "C1=0.5",
        "-o",
        s(&single),
    ]);
    assert_eq!(r.status.code(), Some(0), "{}", stderr(&r));
    let case = lines(&out.join("case_002.csv"));
    assert_eq!(case[0], "T,Q1,DQ1DT");
    assert_eq!(case, lines(&single));
}

#[test]
fn bad_requests_are_refused_with_exit_1() {
    let dir = scratch("bad");
    let model = dir.join("driven.erg");
    std::fs::write(&model, DRIVEN).unwrap();
    let out = dir.join("out");
    let run = |extra: &[&str]| {
        let mut args = vec!["sweep", s(&model), "-o", s(&out)];
        args.extend_from_slice(extra);
        let o = ergon(&args);
        (o.status.code(), stderr(&o))
    };
    let (code, err) = run(&["--param", "w=1:2"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        err,
        "error: --param `w=1:2`: a range is start:stop:count or start:stop:count:log\n"
    );
    let (code, err) = run(&["--param", "K=1,2"]);
    assert_eq!(code, Some(1));
    assert_eq!(
        err,
        "error: --param K: the model has no parameter, coordinate or state `K`; did you mean `k`?\n"
    );
    let (code, err) = run(&[
        "--param",
        "w=1,2",
        "--response",
        "x",
        "--input",
        "F0*sin(w*t)",
    ]);
    assert_eq!(code, Some(1));
    assert!(
        err.starts_with("error: --response needs --omega PARAM"),
        "{err}"
    );
    let (code, err) = run(&[
        "--param",
        "w=1,2",
        "--response",
        "x",
        "--input",
        "F0*sin(W*t)",
        "--omega",
        "w",
    ]);
    assert_eq!(code, Some(1));
    assert!(
        err.starts_with(
            "error: --input `F0*sin(W*t)` is neither an output nor a valid expression of the model\n"
        ),
        "{err}"
    );
    assert!(
        err.contains("--input:1:"),
        "the expression's diagnostic: {err}"
    );
    let (code, err) = run(&["--param", "w=1,2", "--method", "rk5"]);
    assert_eq!(code, Some(1));
    assert!(err.contains("unknown integration method `rk5`"), "{err}");
    assert!(!out.exists(), "nothing is written for a refused sweep");
}

/// `sweep` statements in the model give the same cases and fit as the flags, and a flag
/// replaces the model's sweep of its name.
#[test]
fn sweeps_declared_in_the_model_run_like_the_flags() {
    let dir = scratch("declared");
    let with_flags = dir.join("driven.erg");
    std::fs::write(&with_flags, DRIVEN).unwrap();
    let declared = dir.join("declared.erg");
    let text = format!(
        "{DRIVEN}sweep w = geomspace(0.5, 8, 5)\nsweep c = 0.4, 2*0.4\n\
         sweep response = x, input = F0*sin(w*t), omega = w\n"
    );
    std::fs::write(&declared, text).unwrap();
    let (a, b) = (dir.join("a"), dir.join("b"));
    let o = ergon(&[
        "sweep",
        s(&with_flags),
        "--param",
        "w=0.5:8:5:log",
        "--param",
        "c=0.4,0.8",
        "--response",
        "x",
        "--input",
        "F0*sin(w*t)",
        "--omega",
        "w",
        "-o",
        s(&a),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let o = ergon(&["sweep", s(&declared), "-o", s(&b)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert_eq!(
        lines(&a.join("frequency_response.csv")),
        lines(&b.join("frequency_response.csv"))
    );
    let strip_wall = |p: &Path| -> Vec<String> {
        lines(p)
            .iter()
            .map(|l| {
                let mut f: Vec<&str> = l.split(',').collect();
                f.remove(5);
                f.join(",")
            })
            .collect()
    };
    assert_eq!(
        strip_wall(&a.join("summary.csv")),
        strip_wall(&b.join("summary.csv"))
    );
    for n in 1..=10 {
        let name = format!("case_{n:03}.csv");
        assert_eq!(lines(&a.join(&name)), lines(&b.join(&name)), "{name}");
    }
    // `--param c=...` replaces the model's `sweep c`; `w` keeps the model's five values.
    let c = dir.join("c");
    let o = ergon(&["sweep", s(&declared), "--param", "c=1.5", "-o", s(&c)]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let summary = lines(&c.join("summary.csv"));
    assert_eq!(summary.len(), 6, "{summary:?}");
    assert!(summary[1..]
        .iter()
        .all(|l| l.split(',').nth(2) == Some("1.5")));
}

#[test]
fn a_model_without_sweeps_needs_param() {
    let dir = scratch("nosweep");
    let model = dir.join("driven.erg");
    std::fs::write(&model, DRIVEN).unwrap();
    let o = ergon(&["sweep", s(&model), "-o", s(&dir.join("out"))]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("declares no sweep: give --param NAME=VALUES or write `sweep NAME = v1, v2, ...` in the model"),
        "{}",
        stderr(&o)
    );
}

/// `-j` beyond the limit is refused before any thread is started (it tried to start
/// 100,000).
#[test]
fn too_many_jobs_are_refused() {
    let dir = scratch("jobs");
    let model = dir.join("driven.erg");
    std::fs::write(&model, DRIVEN).unwrap();
    let out = dir.join("out");
    let o = ergon(&[
        "sweep",
        s(&model),
        "-o",
        s(&out),
        "--param",
        "w=1,2",
        "-j",
        "100000",
    ]);
    let err = stderr(&o);
    assert_ne!(o.status.code(), Some(0), "{err}");
    assert!(
        err.contains("100000 is more than the limit of 256 worker threads"),
        "{err}"
    );
    assert!(!out.exists());
}
