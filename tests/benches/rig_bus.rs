//! Rig bus benchmark against the wire time at 115200 baud:
//! 1. round-trip latency per request over the pseudo-terminal to hil_sim's firmware
//!    (a one-register read and the 25-register status block), vs. the request cycle's
//!    wire floor (request and reply frames plus two t3.5 silences);
//! 2. time to apply an 8-winch plan, vs. its motion time (the longest homing plus the
//!    longest trapezoidal move) and vs. the wire time of all its requests.
//!
//! Run: `cargo bench -p formwork-tests --bench rig_bus` (it rebuilds `hil_sim` and
//! `formwork` first when they are older than their sources, see `formwork_tests::bins`).

use std::time::Instant;

use formwork_rig::client::RigClient;
use formwork_rig::validate::validate;
use formwork_shared::profile::Trapezoid;
use formwork_shared::registers as reg;
use formwork_tests::Hil;

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    let rt = tokio::runtime::Builder::new_current_thread()
        .enable_all()
        .build()
        .expect("runtime");
    let hil = Hil::ring(8, |_| {}, &[]);
    let (plan, rig) = (&hil.plan, &hil.rig);
    let bus = &rig.bus;
    println!(
        "bus: {} baud, {} bits a character ({:.1} µs), t3.5 {:.2} ms",
        bus.baud,
        bus.bits_per_char(),
        bus.char_time_s() * 1e6,
        bus.t35_s() * 1e3
    );

    rt.block_on(async {
        let mut client = RigClient::open(rig, &hil.sim.port).expect("open the pty");
        let n = 300;
        let status_words = reg::FAULT_HISTORY_7.last_addr() - reg::PROTOCOL_VERSION.addr + 1;
        for (what, words) in [("read PLAN_ID (i32)", 1u16), ("read status block", status_words)] {
            let mut times = Vec::with_capacity(n);
            for i in 0..n {
                let unit = 1 + (i % 8) as u8;
                let t = Instant::now();
                if words == 1 {
                    client.plan_id(unit).await.map(|_| ()).expect("read");
                } else {
                    client.status(unit).await.map(|_| ()).expect("read");
                }
                times.push(t.elapsed().as_secs_f64());
            }
            times.sort_by(f64::total_cmp);
            let req = 8;
            let resp = 5 + 2 * usize::from(if words == 1 { 2 } else { words });
            let wire = bus.round_trip_wire_s(req, resp);
            let median = percentile(&times, 0.5);
            println!(
                "{what:<18} ({req}+{resp} bytes): median {:.2} ms, p99 {:.2} ms; wire floor {:.2} ms; ratio {:.2}",
                median * 1e3,
                percentile(&times, 0.99) * 1e3,
                wire * 1e3,
                median / wire
            );
        }
    });

    let assignments = validate(plan, rig).expect("plan fits the rig");
    let report = rt.block_on(async {
        let mut client = RigClient::open(rig, &hil.sim.port).expect("open the pty");
        client
            .apply(&assignments, plan.plan_id(), &Default::default())
            .await
            .expect("apply")
    });
    assert!(report.ok(), "apply failed: {report:?}");
    let m = &rig.motion;
    let start_len = rig.devices[0].min_length_m;
    let homing = (start_len - rig.devices[0].home_length_m) / m.homing_velocity_m_s;
    let home = rig.devices[0].home_length_m;
    let longest_move = plan
        .strings
        .iter()
        .map(|s| {
            Trapezoid::plan(
                home,
                0.0,
                s.unloaded_length_m,
                m.max_velocity_m_s,
                m.max_accel_m_s2,
            )
            .map(|t| t.duration())
            .unwrap_or(0.0)
        })
        .fold(0.0, f64::max);
    let motion = homing + longest_move;
    let per_request = bus.round_trip_wire_s(8, 55);
    let wire = report.bus.attempts as f64 * per_request;
    println!(
        "apply 8 winches: {:.2} s, {} requests; motion time {:.2} s (ratio {:.2}); \
         wire time of its requests ≤ {:.2} s (bus busy {:.0} %)",
        report.elapsed_s,
        report.bus.requests,
        motion,
        report.elapsed_s / motion,
        wire,
        100.0 * wire / report.elapsed_s
    );
}
