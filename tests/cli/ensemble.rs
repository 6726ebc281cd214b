//! `sheetflow ensemble` on this machine: members differ only in their seeds, resume member by
//! member, and a member that stops is reported with its error while the others go on.

use crate::common::*;

/// An ensemble of three members of the quick case: three run folders whose cases differ
/// only in their seeds, one record, and `post` on the folder judging each observation by the
/// members' mean ± standard error. Asked again for four members, it keeps the three finished
/// ones (their summaries untouched) and runs only the fourth.
#[test]
fn ensemble_runs_members_that_differ_in_their_seeds_and_resumes_member_by_member() {
    let dir = tempfile::tempdir().unwrap();
    let case = write_case(dir.path(), "quick.toml", &quick_case(&[]));
    let out = dir.path().join("ens");
    let ensemble = |n: &str| {
        sheetflow(
            dir.path(),
            &[
                "ensemble",
                case.to_str().unwrap(),
                "--members",
                n,
                "--out",
                out.to_str().unwrap(),
            ],
        )
    };
    let printed = succeeded(&ensemble("3"));
    assert!(printed.contains("3 finished, 0 failed"), "{printed}");
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    let members = record["members"].as_array().unwrap();
    assert_eq!(members.len(), 3);
    for (k, m) in members.iter().enumerate() {
        assert_eq!(m["state"], "done", "{m}");
        assert_eq!(m["bed_seed"].as_u64(), Some(1 + k as u64), "{m}");
        let folder = out.join(m["folder"].as_str().unwrap());
        assert!(folder.join("summary.json").is_file() && folder.join("snapshots").is_dir());
    }
    let beds: Vec<Vec<u8>> = (1..=3)
        .map(|k| std::fs::read(out.join(format!("members/{k:02}/bed.json"))).unwrap())
        .collect();
    assert!(
        beds[0] != beds[1] && beds[1] != beds[2],
        "the members' beds must differ"
    );
    let posted = succeeded(&sheetflow(dir.path(), &["post", out.to_str().unwrap()]));
    assert!(posted.contains("the paper observes"), "{posted}");
    let report = std::fs::read_to_string(out.join("post/report.md")).unwrap();
    assert!(report.contains("An ensemble of 3 members"), "{report}");
    let rows = report_rows(&report);
    assert!(rows.iter().any(|r| r[1].contains(" ± ")), "no mean ± SE in {rows:?}");
    for row in &rows {
        assert!(["yes", "**no**"].contains(&row[2].as_str()), "verdict {:?}", row[2]);
    }
    let kept = std::fs::read(out.join("members/01/summary.json")).unwrap();
    let printed = succeeded(&ensemble("4"));
    assert!(printed.contains("4 finished"), "{printed}");
    assert_eq!(std::fs::read(out.join("members/01/summary.json")).unwrap(), kept);
    assert!(stderr(&ensemble("4")).contains("4 members (4 finished before)"));
}

/// Members that stop are reported with their error, and the ensemble says the others are
/// kept: the violent flow of the overlap test stops every member on an overlap, so the
/// command fails naming it, the record holds each member's error, and `post` refuses a
/// folder with no finished member, saying how to finish them.
#[test]
fn ensemble_reports_a_member_that_stops_with_its_error() {
    let dir = tempfile::tempdir().unwrap();
    let text = violent_case();
    let case = write_case(dir.path(), "violent.toml", &text);
    let out = dir.path().join("ens");
    let o = sheetflow(
        dir.path(),
        &[
            "ensemble",
            case.to_str().unwrap(),
            "--members",
            "2",
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(o.status.code(), Some(1), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("member 01 failed") && err.contains("overlap by"), "{err}");
    assert!(err.contains("the other members are kept"), "{err}");
    let record: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("ensemble.json")).unwrap()).unwrap();
    for m in record["members"].as_array().unwrap() {
        assert_eq!(m["state"], "failed", "{m}");
        assert!(m["error"].as_str().unwrap().contains("the contact lies"), "{m}");
    }
    let refused = refused(&sheetflow(dir.path(), &["post", out.to_str().unwrap()]));
    assert!(refused.contains("no member of the ensemble"), "{refused}");
}
