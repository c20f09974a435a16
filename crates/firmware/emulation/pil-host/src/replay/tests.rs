use super::*;

/// The SMC-NDO controller's first 300 reference-run periods, host outputs.
fn prepared(c: Controller) -> Prepared {
    let mut p = prepare(c, Source::Reference, Probe::Step).unwrap_or_else(|e| panic!("{e}"));
    p.inputs.truncate(300);
    p.host.truncate(300);
    p
}

#[test]
fn identical_outputs_pass() {
    let p = prepared(Controller::SmcNdo);
    assert_eq!(p.inputs.len(), 300);
    assert_eq!(
        compare(&p.host, &p.host.clone(), &p.inputs, p.header.scalar),
        Ok(())
    );
}

#[test]
fn a_one_bit_difference_is_reported_with_step_and_signal() {
    for c in [Controller::SmcNdo, Controller::SmcNdoFixed, Controller::Pid] {
        let p = prepared(c);
        for (step, signal) in [(0, 0), (42, 9), (299, 16), (7, 17)] {
            let mut target = p.host.clone();
            target[step].0[signal] ^= 1;
            let err = compare(&p.host, &target, &p.inputs, p.header.scalar)
                .err()
                .unwrap_or_default();
            let want = format!("step {step}, signal {}", SIGNALS[signal]);
            assert!(err.contains(&want), "{c}: {err}");
        }
    }
}

#[test]
fn fixed_point_mismatches_print_q16_16_values() {
    let p = prepared(Controller::SmcNdoFixed);
    let mut target = p.host.clone();
    // τ_R of step 5 set to raw 0x0001_8000 = 1.5 N m.
    target[5].0[9] = 0x0001_8000;
    let err = compare(&p.host, &target, &p.inputs, ScalarKind::I16F16)
        .err()
        .unwrap_or_default();
    assert!(err.contains("target 1.5 (raw 0x00018000)"), "{err}");
}

#[test]
fn a_short_or_ragged_output_file_is_an_error() {
    let p = prepared(Controller::Smc);
    let bytes: Vec<u8> = p.host.iter().flat_map(Output::to_bytes).collect();
    assert_eq!(decode(&bytes, 300).map(|v| v.len()), Ok(300));
    assert!(decode(&bytes[..bytes.len() - 1], 300).is_err());
    assert!(decode(&bytes[..bytes.len() - OUTPUT_BYTES], 300).is_err());
}

#[test]
fn the_kernel_check_against_the_sil_can_fail() {
    let reference = reference::load(Controller::SmcNdo).unwrap_or_else(|e| panic!("{e}"));
    let tape = reference::host_run(&reference).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(tape.outputs.len(), 40_000, "spec: 40 s at 1 kHz");
    let inputs: Vec<Input> = tape.observations.iter().map(reference::input).collect();
    let mut host = host_outputs(&reference.header, &inputs).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(
        check_against_sil(&host, &tape.outputs, &reference.header),
        Ok(())
    );
    host[39_999].0[16] ^= 1; // d̂_L of the last step
    let err = check_against_sil(&host, &tape.outputs, &reference.header)
        .err()
        .unwrap_or_default();
    assert!(err.contains("step 39999, signal d_hat_l"), "{err}");
}

#[test]
fn a_sil_export_file_gives_the_same_inputs_and_outputs() {
    let reference = reference::load(Controller::SmcNdoFixed).unwrap_or_else(|e| panic!("{e}"));
    let tape = reference::host_run(&reference).unwrap_or_else(|e| panic!("{e}"));
    let records: Vec<ndo_smc_sil::report::replay::ReplayRecord> = tape
        .observations
        .iter()
        .zip(&tape.outputs)
        .map(|(i, o)| ndo_smc_sil::report::replay::ReplayRecord {
            input: *i,
            output: *o,
        })
        .collect();
    let dir = std::env::temp_dir().join(format!("pil-host-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{e}"));
    let file = dir.join("paper-figures-smc_ndo_fixed.bin");
    std::fs::write(&file, ndo_smc_sil::report::replay::encode(&records))
        .unwrap_or_else(|e| panic!("{e}"));
    let from_file = prepare(
        Controller::SmcNdoFixed,
        Source::SilFile(file.clone()),
        Probe::Step,
    )
    .unwrap_or_else(|e| panic!("{e}"));
    let in_memory = prepare(Controller::SmcNdoFixed, Source::Reference, Probe::Step)
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(from_file.inputs, in_memory.inputs);
    assert_eq!(from_file.host, in_memory.host);
    // The same file against another controller's law fails the kernel-vs-SIL check.
    assert!(prepare(Controller::SmcNdo, Source::SilFile(file), Probe::Step).is_err());
    let _ = std::fs::remove_dir_all(&dir);
}
