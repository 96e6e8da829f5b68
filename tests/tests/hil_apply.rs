//! HIL: a 4-winch plan applied through the real `formwork rig apply` to the real
//! firmware in `hil_sim`, verified by the client and by `rig status`.

use formwork_tests::Hil;

#[test]
fn four_winch_plan_is_applied_and_verified() {
    let hil = Hil::ring(4, |_| {}, &[]);
    let plan_id = format!("{:#010x}", hil.plan.plan_id());

    let applied = hil.apply();
    let report = applied.ok();
    assert_eq!(report["plan_id"], plan_id);
    assert_eq!(applied.devices().len(), 4);
    hil.assert_holding(&applied);
    for (d, s) in applied.devices().iter().zip(&hil.plan.strings) {
        assert_eq!(d["support"], s.id.as_str());
    }

    let status = hil.status();
    status.ok();
    assert_eq!(status.devices().len(), 4);
    for (d, s) in status.devices().iter().zip(&hil.plan.strings) {
        assert_eq!(d["status"]["state"], "Holding", "{d}");
        assert_eq!(d["plan_id"], plan_id);
        let measured = d["status"]["measured_length_m"].as_f64().unwrap();
        assert!((measured - s.unloaded_length_m).abs() <= hil.rig.motion.verify_tolerance_m);
    }
    assert!(
        hil.sim.terminate().success(),
        "hil_sim exits cleanly on SIGTERM"
    );
}
