//! The reader takes good records, names the bad field, and the table shows one row per case.

use super::*;
use crate::report::firmware::markdown;
use crate::test_util::scratch_dir;

const FLOOD: &str = r#"{
  "format": 1,
  "command": "ndo-smc-pil-host flood --board microbit",
  "check": "flood",
  "board": "microbit",
  "cases": [
    {"name": "junk_at_line_rate", "injected": "12 junk bytes a period",
     "response": "dropped 1253 | acted on 675 valid only", "criterion": "records identical",
     "pass": true},
    {"name": "tick_timing", "injected": "the flood", "response": "tick max 12754 ≠ quiet",
     "criterion": "same count every period", "pass": false}
  ]
}"#;

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn a_good_record_reads_back_every_field() {
    let dir = scratch_dir("fwfaults-good");
    let r = read_record(&write(&dir, "flood-microbit.json", FLOOD)).unwrap();
    assert_eq!(
        (r.format, r.check.as_str(), r.board.as_str()),
        (1, "flood", "microbit")
    );
    assert_eq!(r.cases.len(), 2);
    assert_eq!(r.cases[0].name, "junk_at_line_rate");
    assert!(r.cases[0].pass && !r.cases[1].pass);
    assert_eq!(r.cases[1].response, "tick max 12754 ≠ quiet");
}

#[test]
fn write_record_round_trips_and_leaves_no_temporary_file() {
    let dir = scratch_dir("fwfaults-write");
    let rec: FaultRecord = serde_json::from_str(FLOOD).unwrap();
    let path = dir.join("sub").join("flood-microbit.json");
    write_record(&path, &rec).unwrap();
    assert_eq!(read_record(&path).unwrap(), rec);
    let names: Vec<_> = std::fs::read_dir(path.parent().unwrap())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names, ["flood-microbit.json"]);
}

#[test]
fn a_missing_folder_is_not_measured_and_says_how_to_measure() {
    let dir = scratch_dir("fwfaults-missing").join("absent");
    let read = read_dir(&dir);
    assert!(read.as_ref().unwrap().is_empty());
    let md = markdown(&dir, &read);
    assert!(
        md.contains("Not measured yet: run `cargo xtask pil`"),
        "{md}"
    );
    assert!(!md.contains("| board |"));
    // An empty folder reads the same.
    let empty = scratch_dir("fwfaults-empty");
    assert!(markdown(&empty, &read_dir(&empty)).contains("Not measured yet"));
}

#[test]
fn malformed_records_name_the_file_and_the_field() {
    let dir = scratch_dir("fwfaults-bad");
    let wrong_type = write(
        &dir,
        "a.json",
        &FLOOD.replacen("\"pass\": false", "\"pass\": \"no\"", 1),
    );
    let e = read_record(&wrong_type).unwrap_err().to_string();
    assert!(
        e.contains("a.json") && e.contains("field `cases[1].pass`"),
        "{e}"
    );

    let missing = write(
        &dir,
        "b.json",
        &FLOOD.replacen("\"board\": \"microbit\",", "", 1),
    );
    let e = read_record(&missing).unwrap_err().to_string();
    assert!(
        e.contains("b.json") && e.contains("missing field `board`"),
        "{e}"
    );

    let v2 = write(
        &dir,
        "c.json",
        &FLOOD.replacen("\"format\": 1", "\"format\": 2", 1),
    );
    let e = read_record(&v2).unwrap_err();
    assert!(matches!(e, RecordError::Format { format: 2, .. }), "{e}");
    assert!(e.to_string().contains("field `format`: 2"));

    let garbage = write(&dir, "d.json", "{ not json");
    assert!(matches!(
        read_record(&garbage),
        Err(RecordError::Json { .. })
    ));
}

#[test]
fn the_table_has_one_row_per_case_and_shows_unreadable_files() {
    let dir = scratch_dir("fwfaults-table");
    write(&dir, "flood-microbit.json", FLOOD);
    write(&dir, "watchdog-mps2-an386.json", "[]");
    write(&dir, "notes.txt", "not a record");
    let read = read_dir(&dir);
    assert_eq!(read.as_ref().unwrap().len(), 2, "only *.json");
    let md = markdown(&dir, &read);
    assert!(md.contains("#### Firmware faults (PIL on QEMU, from `cargo xtask pil`)"));
    // The `|` inside the response is escaped, so the row keeps its 7 columns.
    assert!(
        md.contains(
            "| microbit | flood | `junk_at_line_rate` | 12 junk bytes a period | \
             dropped 1253 \\| acted on 675 valid only | records identical | pass |"
        ),
        "{md}"
    );
    assert!(
        md.contains(
            "| microbit | flood | `tick_timing` | the flood | tick max 12754 ≠ quiet | \
             same count every period | **FAIL** |"
        ),
        "{md}"
    );
    let rows = md.lines().filter(|l| l.starts_with("| microbit")).count();
    assert_eq!(rows, 2);
    assert!(md.contains("_Record unreadable: "), "{md}");
    assert!(md.contains("watchdog-mps2-an386.json"), "{md}");
    assert!(md.contains("`ndo-smc-pil-host flood --board microbit`"));
}
