//! Sharded sweeps end to end: `ergon sweep --shard I/N` in separate processes, then `ergon
//! sweep --merge`, give the files of one unsharded run; `--slurm` writes the job scripts.

mod common;

use std::path::Path;

use common::{ergon, scratch, stderr};

fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The CSV without its `wall_s` column (the one field that is a measurement of the machine,
/// different in every run, sharded or not).
fn without_wall(text: &str) -> Vec<Vec<String>> {
    let mut r = csv_rows(text);
    let col = r[0]
        .iter()
        .position(|c| c == "wall_s")
        .expect("a wall_s column");
    for row in &mut r {
        row.remove(col);
    }
    r
}

fn csv_rows(text: &str) -> Vec<Vec<String>> {
    text.lines()
        .map(|l| l.split(',').map(String::from).collect())
        .collect()
}

/// The 18 cases of the driven oscillator with its declared frequency response, run whole
/// and as 4 shards in 4 processes at once.
#[test]
fn shards_in_separate_processes_merge_into_the_unsharded_files() {
    let dir = scratch("shards");
    let whole = dir.join("whole");
    let o = ergon(&["sweep", "models/driven_oscillator.erg", "-o", s(&whole)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let parts = dir.join("parts");
    let children: Vec<_> = (1..=4)
        .map(|i| {
            std::process::Command::new(env!("CARGO_BIN_EXE_ergon"))
                .args(["sweep", "models/driven_oscillator.erg", "-j", "1"])
                .args(["--shard", &format!("{i}/4"), "-o", s(&parts)])
                .current_dir(common::root())
                .output()
                .expect("ergon runs")
        })
        .collect();
    for (i, o) in children.iter().enumerate() {
        assert!(o.status.success(), "shard {}: {}", i + 1, stderr(o));
        assert!(
            stderr(o).contains(&format!("(shard {}/4 of 18)", i + 1)),
            "{}",
            stderr(o)
        );
    }
    // Shard 2 of 4 ran cases 2, 6, 10, 14, 18.
    let part2 = read(&parts.join("shard_2_of_4.summary.csv"));
    let numbers: Vec<String> = csv_rows(&part2)[1..].iter().map(|r| r[0].clone()).collect();
    assert_eq!(numbers, ["2", "6", "10", "14", "18"]);
    // Every case's CSV is the unsharded run's, byte for byte.
    for k in 1..=18 {
        let name = format!("case_{k:03}.csv");
        assert_eq!(read(&parts.join(&name)), read(&whole.join(&name)), "{name}");
    }
    let merged = dir.join("merged");
    let o = ergon(&["sweep", "--merge", s(&parts), "-o", s(&merged)]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("merged 4 shards: 18 cases"),
        "{}",
        stderr(&o)
    );
    assert_eq!(
        read(&merged.join("frequency_response.csv")),
        read(&whole.join("frequency_response.csv"))
    );
    let (a, b) = (
        read(&merged.join("summary.csv")),
        read(&whole.join("summary.csv")),
    );
    assert_eq!(without_wall(&a), without_wall(&b));
}

#[test]
fn a_missing_shard_is_named_and_a_bad_split_refused() {
    let dir = scratch("shard-missing");
    for i in [1, 3] {
        let o = ergon(&[
            "sweep",
            "models/spring_chain3.erg",
            "--param",
            "k=10,20,30,40,50",
            "--shard",
            &format!("{i}/3"),
            "-o",
            s(&dir),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let o = ergon(&["sweep", "--merge", s(&dir)]);
    assert_eq!(o.status.code(), Some(1));
    assert!(
        stderr(&o).contains("shard 2/3 of the sweep is missing"),
        "{}",
        stderr(&o)
    );
    for bad in ["0/3", "4/3", "3", "a/b", "1/0"] {
        let o = ergon(&[
            "sweep",
            "models/spring_chain3.erg",
            "--param",
            "k=1,2",
            "--shard",
            bad,
        ]);
        assert_eq!(o.status.code(), Some(1), "{bad}");
        assert!(
            stderr(&o).contains(&format!("--shard `{bad}`")),
            "{}",
            stderr(&o)
        );
    }
}

#[test]
fn slurm_writes_an_array_a_dependent_merge_and_a_submit_script() {
    let dir = scratch("slurm");
    let o = ergon(&[
        "sweep",
        "models/spring_chain3.erg",
        "--param",
        "k=10:50:9",
        "--slurm",
        "--shards",
        "3",
        "-o",
        s(&dir),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let array = read(&dir.join("sweep.slurm"));
    assert!(array.contains("#SBATCH --array=1-3\n"), "{array}");
    assert!(
        array.contains("--shard \"${SLURM_ARRAY_TASK_ID}/3\""),
        "{array}"
    );
    assert!(
        array.contains("sweep models/spring_chain3.erg --param k=10:50:9 "),
        "{array}"
    );
    let exec = array.lines().last().unwrap();
    assert!(
        !exec.contains("--slurm") && !exec.contains("--shards"),
        "{exec}"
    );
    let merge = read(&dir.join("merge.slurm"));
    assert!(merge.contains("sweep --merge"), "{merge}");
    let submit = read(&dir.join("submit.sh"));
    assert!(submit.contains("--dependency=afterany:"), "{submit}");
    // Nothing ran.
    assert!(!dir.join("summary.csv").exists() && !dir.join("case_001.csv").exists());
    // The array task's command, run by hand as Slurm would run it, is a working shard.
    let line = array.lines().last().unwrap();
    let o = std::process::Command::new("bash")
        .arg("-c")
        .arg(line.replacen("exec ", "", 1))
        .env("SLURM_ARRAY_TASK_ID", "2")
        .current_dir(common::root())
        .output()
        .unwrap();
    assert!(o.status.success(), "{line}: {}", stderr(&o));
    let part = read(&dir.join("shard_2_of_3.summary.csv"));
    let numbers: Vec<String> = csv_rows(&part)[1..].iter().map(|r| r[0].clone()).collect();
    assert_eq!(numbers, ["2", "5", "8"]);
}
