//! A small evaluation, whole and as shards merged: the same bytes; the gains file and the
//! merge of mixed parts refused by name.

use super::*;
use crate::batch::testing::{assert_same_bytes, read};
use crate::batch::{Part, read_part};
use crate::run::merge::{MergeCommandError, MergedBatch, merge as merge_any};
use crate::test_util::scratch_dir;
use crate::tune::fixtures::{small_ensemble, tune_request};
use crate::tune::space::gains_toml;

/// Two tuning and two held-out members, 6 s runs, on a circle and a lemniscate.
fn small() -> String {
    small_ensemble(2, 2, "noise_std_dev = [0.0, 0.01]\n")
}

fn request(dir: &Path, selection: Selection, gains: Option<PathBuf>) -> Request {
    let file = dir.join("small.toml");
    std::fs::write(&file, small()).unwrap();
    Request {
        scenario: Some(file),
        controller: Controller::SmcNdo,
        gains,
        selection,
        shard: None,
        out: dir.to_path_buf(),
    }
}

#[test]
fn three_shards_merged_in_shuffled_order_write_the_bytes_of_the_whole_evaluation() {
    let dir = scratch_dir("evaluate-shards");
    let p = prepare(&request(&dir, Selection::All, None)).unwrap();
    let whole = run(&p, None, &dir.join("whole")).unwrap();
    assert_eq!((whole.items.clone(), whole.total), (0..4, 4));

    let parts_dir = dir.join("parts");
    let mut parts = Vec::new();
    for i in [1, 2, 0] {
        let w = run(&p, Some(Shard::new(i, 3).unwrap()), &parts_dir).unwrap();
        assert!(w.summary.is_empty(), "a shard has no summary");
        parts.push(w.files[0].clone());
    }
    assert!(
        parts[0].ends_with("evaluation-part-1-of-3.json"),
        "{parts:?}"
    );
    parts.swap(0, 2); // 0, 2, 1
    let MergedBatch::Evaluation(merged) = merge_any(&parts, &dir.join("merged")).unwrap() else {
        panic!("not merged as an evaluation");
    };
    assert_eq!(merged.summary, whole.summary);
    assert_same_bytes(
        &dir.join("whole"),
        &dir.join("merged"),
        &["evaluation.json", "evaluation.md"],
    );

    // The file holds every member with its set, and each set's means are the means of
    // its members' metrics as written.
    let json: serde_json::Value =
        serde_json::from_slice(&read(&dir.join("merged"), "evaluation.json")).unwrap();
    assert_eq!(json["kind"], EVALUATION_KIND);
    assert_eq!(json["controller"], "smc_ndo");
    assert_eq!(json["gains"]["lambda"], 25.0);
    let members = json["members"].as_array().unwrap();
    let sets: Vec<&str> = members.iter().map(|m| m["set"].as_str().unwrap()).collect();
    assert_eq!(sets, ["tuning", "tuning", "held_out", "held_out"]);
    for (k, m) in members.iter().enumerate() {
        assert_eq!(
            (m["index"].as_u64(), m["draw"]["index"].as_u64()),
            (Some(k as u64), Some(k as u64))
        );
        assert!(m["metrics"]["dev_max"].is_f64(), "{m}");
    }
    for (s, at) in json["sets"].as_array().unwrap().iter().zip([0..2, 2..4]) {
        let mean = |field: &str| {
            members[at.clone()]
                .iter()
                .map(|m| m["metrics"][field].as_f64().unwrap())
                .sum::<f64>()
                / 2.0
        };
        assert_eq!(s["members"], 2);
        assert_eq!(s["dev_rms_mean"].as_f64().unwrap(), mean("dev_rms"));
        assert_eq!(s["hf_u_mean"].as_f64().unwrap(), mean("hf_u"));
    }
    let md = String::from_utf8(read(&dir.join("merged"), "evaluation.md")).unwrap();
    assert!(
        md.contains("| tuning | 2 |") && md.contains("| held-out | 2 |"),
        "{md}"
    );
}

#[test]
fn the_held_out_set_alone_is_the_same_members_as_in_the_whole_ensemble() {
    let dir = scratch_dir("evaluate-held-out");
    let p = prepare(&request(&dir, Selection::HeldOut, None)).unwrap();
    assert_eq!(p.members(), 2..4);
    // Shard 1/2 of the held-out set is member 3 alone.
    let w = run(&p, Some(Shard::new(1, 2).unwrap()), &dir).unwrap();
    assert_eq!((w.items, w.total), (3..4, 2));
    let part: Part<EvaluationHeader, MemberResult> = read_part(&w.files[0], PART_KIND).unwrap();
    let direct = p.ensemble.evaluate(3, Controller::SmcNdo, p.law()).unwrap();
    assert_eq!(part.items[0].index, 1);
    assert_eq!(outcome(&part.items[0].result), direct);
    assert_eq!(part.header.first_member, 2);
}

#[test]
fn an_evaluation_part_and_a_sweep_part_are_not_merged_and_both_are_named() {
    let dir = scratch_dir("evaluate-mixed");
    let p = prepare(&request(&dir, Selection::Tuning, None)).unwrap();
    // Shard 0/3 of two members holds none: a real part file that runs nothing.
    let eval_part = run(&p, Some(Shard::new(0, 3).unwrap()), &dir)
        .unwrap()
        .files[0]
        .clone();
    let sweep_file = dir.join("sweep.toml");
    std::fs::write(
        &sweep_file,
        "presets = [\"paper-table\"]\ncontrollers = [\"smc\"]\n[run]\nduration_s = 5.1\n[studies]\n",
    )
    .unwrap();
    let plan = crate::sweep::prepare(Some(&sweep_file), &[], &[]).unwrap();
    let sweep_part = crate::sweep::run(&plan, 1, Some(Shard::new(0, 2).unwrap()), &dir)
        .unwrap()
        .files[0]
        .clone();
    let e = merge_any(&[eval_part.clone(), sweep_part.clone()], &dir.join("m")).unwrap_err();
    match &e {
        MergeCommandError::MixedKinds {
            first_file,
            first_kind,
            second_file,
            second_kind,
        } => {
            assert_eq!((first_file, second_file), (&eval_part, &sweep_part));
            assert_eq!(
                (first_kind.as_str(), second_kind.as_str()),
                (PART_KIND, crate::sweep::PART_KIND)
            );
        }
        other => panic!("{other:?}"),
    }
    let text = e.to_string();
    assert!(
        text.contains("evaluation-part-0-of-3.json") && text.contains("sweep-part-0-of-2.json"),
        "{text}"
    );
    assert!(!dir.join("m").exists(), "nothing written");
}

#[test]
fn a_gains_file_is_read_as_the_scenario_reads_it_and_a_bad_one_is_named() {
    let dir = scratch_dir("evaluate-gains");
    let base = prepare(&request(&dir, Selection::HeldOut, None)).unwrap();
    let LawConfig::Ndo {
        mut gains,
        fixed_point,
    } = *base.law()
    else {
        panic!("not smc_ndo");
    };
    gains.smc.lambda = 31.5;
    let tuned = LawConfig::Ndo { gains, fixed_point };
    let file = dir.join("gains.toml");
    std::fs::write(&file, gains_toml(Controller::SmcNdo, &tuned, "tuned")).unwrap();
    let p = prepare(&request(&dir, Selection::HeldOut, Some(file.clone()))).unwrap();
    assert_eq!(*p.law(), tuned);
    assert_ne!(
        fingerprint(&p),
        fingerprint(&base),
        "the gains are in the fingerprint"
    );
    assert_eq!(Job::header(&p).gains["lambda"].as_float(), Some(31.5));

    let cases = [
        ("[smc_ndo]\nlamda = 30.0\n", "lamda"),
        ("[smc_ndo]\nlambda = 30.0\n[run]\nduration_s = 5.0\n", "run"),
        ("[smc]\nlambda = 30.0\n", "smc"),
        ("[smc_ndo]\nlambda = -1.0\n", "lambda"),
    ];
    for (text, named) in cases {
        std::fs::write(&file, text).unwrap();
        let e = prepare(&request(&dir, Selection::HeldOut, Some(file.clone())))
            .unwrap_err()
            .to_string();
        assert!(e.contains(named) && e.contains("gains.toml"), "{text}: {e}");
    }
    std::fs::write(&file, "[smc_ndo]\nlamda = 30.0\n").unwrap();
    let e = prepare(&request(&dir, Selection::HeldOut, Some(file.clone())))
        .unwrap_err()
        .to_string();
    assert!(e.contains("unknown field `lamda`"), "{e}");
    std::fs::write(&file, "[smc]\nlambda = 30.0\n").unwrap();
    let e = prepare(&request(&dir, Selection::HeldOut, Some(file)))
        .unwrap_err()
        .to_string();
    assert!(e.contains("no [smc_ndo] table"), "{e}");
}

#[test]
fn the_fingerprint_follows_the_selection_the_controller_and_the_scenario() {
    let dir = scratch_dir("evaluate-fingerprint");
    let base = fingerprint(&prepare(&request(&dir, Selection::HeldOut, None)).unwrap());
    // A comment and another file name: the same batch.
    let other = dir.join("other.toml");
    std::fs::write(&other, format!("# a comment\n{}", small())).unwrap();
    let same = Request {
        scenario: Some(other.clone()),
        ..request(&dir, Selection::HeldOut, None)
    };
    assert_eq!(fingerprint(&prepare(&same).unwrap()), base);
    for s in [Selection::Tuning, Selection::All] {
        assert_ne!(
            fingerprint(&prepare(&request(&dir, s, None)).unwrap()),
            base
        );
    }
    let smc = Request {
        controller: Controller::Smc,
        ..request(&dir, Selection::HeldOut, None)
    };
    assert_ne!(fingerprint(&prepare(&smc).unwrap()), base);
    std::fs::write(
        &other,
        small().replace("tuning_members = 2", "tuning_members = 2\nseed = 9"),
    )
    .unwrap();
    assert_ne!(fingerprint(&prepare(&same).unwrap()), base);
}

#[test]
fn the_tuned_gains_score_on_the_held_out_set_what_tune_reported() {
    use crate::tune::job::tune;
    let dir = scratch_dir("evaluate-after-tune");
    let file = dir.join("small.toml");
    std::fs::write(&file, small().replace("[tune]", "[tune]\nevaluations = 3")).unwrap();
    let t = tune(&tune_request(&file, &dir.join("tune"))).unwrap();
    let tuned = &t.record.weights[0].tuned;
    let p = prepare(&Request {
        scenario: Some(file),
        controller: Controller::SmcNdo,
        gains: Some(dir.join("tune/gains.toml")),
        selection: Selection::HeldOut,
        shard: None,
        out: dir.join("eval"),
    })
    .unwrap();
    let w = run(&p, None, &dir.join("eval")).unwrap();
    let held = w.summary[0];
    assert_eq!(held.set, Set::HeldOut);
    assert_eq!(
        (held.dev_rms_mean, held.hf_u_mean),
        (tuned.held_out.dev_rms, tuned.held_out.hf_u)
    );
    let json: serde_json::Value =
        serde_json::from_slice(&read(&dir.join("eval"), "evaluation.json")).unwrap();
    let metrics: Vec<Option<Metrics>> = json["members"]
        .as_array()
        .unwrap()
        .iter()
        .map(|m| serde_json::from_value(m["metrics"].clone()).unwrap())
        .collect();
    assert_eq!(metrics, tuned.held_out_metrics);
}
