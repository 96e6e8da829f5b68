//! Property tests over random input: byte streams with random timing, frames with a
//! valid CRC around random PDUs, corrupted frames, random sensor readings and clock
//! jumps. The controller never panics, never answers a frame whose CRC is wrong, and
//! every answer is a well-formed frame from its own unit.

use super::mock::{Rig, UNIT};
use formwork_shared::crc::crc_ok;
use formwork_shared::frame::{parse_adu, AduWriter, MAX_ADU};
use formwork_shared::registers::{i32_to_words, REGISTERS};
use proptest::collection::vec;
use proptest::prelude::*;
use std::vec::Vec;

#[derive(Debug, Clone)]
enum Segment {
    /// A CRC-valid frame around an arbitrary PDU (function code biased to ours).
    Valid { unit: u8, pdu: Vec<u8> },
    /// The same, with one byte corrupted.
    Corrupt {
        unit: u8,
        pdu: Vec<u8>,
        at: usize,
        xor: u8,
    },
    /// Noise.
    Noise(Vec<u8>),
}

fn pdu() -> impl Strategy<Value = Vec<u8>> {
    let fc = prop_oneof![
        Just(0x03u8),
        Just(0x04),
        Just(0x06),
        Just(0x08),
        Just(0x10),
        Just(0x2B),
        any::<u8>()
    ];
    (fc, vec(any::<u8>(), 0..40)).prop_map(|(fc, mut body)| {
        body.insert(0, fc);
        body
    })
}

fn unit() -> impl Strategy<Value = u8> {
    prop_oneof![Just(UNIT), Just(0u8), any::<u8>()]
}

fn segment() -> impl Strategy<Value = Segment> {
    prop_oneof![
        (unit(), pdu()).prop_map(|(unit, pdu)| Segment::Valid { unit, pdu }),
        (unit(), pdu(), any::<usize>(), 1u8..=255)
            .prop_map(|(unit, pdu, at, xor)| Segment::Corrupt { unit, pdu, at, xor }),
        vec(any::<u8>(), 1..300).prop_map(Segment::Noise),
    ]
}

fn frame(unit: u8, pdu: &[u8]) -> Vec<u8> {
    let mut buf = [0u8; MAX_ADU];
    let n = AduWriter::new(&mut buf, unit).bytes(pdu).finish().unwrap();
    buf[..n].to_vec()
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(256))]

    #[test]
    fn random_streams_never_panic_and_bad_crc_is_never_answered(
        segments in vec((segment(), any::<usize>(), 0u64..3_000), 1..8),
        fast in any::<bool>(),
    ) {
        let mut rig = Rig::new(if fast { 115_200 } else { 9_600 });
        for (seg, gap_at, gap_us) in segments {
            let bytes = match seg {
                Segment::Valid { unit, pdu } => frame(unit, &pdu),
                Segment::Corrupt { unit, pdu, at, xor } => {
                    let mut f = frame(unit, &pdu);
                    let i = at % f.len();
                    f[i] ^= xor;
                    f
                }
                Segment::Noise(bytes) => bytes,
            };
            let gap_at = gap_at % (bytes.len() + 1);
            let reply = rig.send_raw_with_gap(&bytes, gap_at, gap_us);
            if !crc_ok(&bytes) || bytes.len() > MAX_ADU {
                prop_assert!(reply.is_empty(), "answered a bad frame {bytes:02X?}");
            }
            if !reply.is_empty() {
                let adu = parse_adu(&reply);
                prop_assert!(adu.is_ok(), "malformed reply {reply:02X?}");
                prop_assert_eq!(reply[0], UNIT);
                prop_assert_eq!(bytes[0], UNIT);
            }
        }
    }

    #[test]
    fn random_sensors_clock_and_writes_never_panic(
        steps in vec(
            (
                0u64..3_000_000,
                prop_oneof![Just(super::mock::UNLOADED_N), Just(f64::NAN), Just(f64::INFINITY), any::<f64>()],
                any::<bool>(), any::<bool>(), any::<bool>(), any::<i64>(),
                0usize..REGISTERS.len(), any::<i32>(),
            ),
            1..24,
        ),
    ) {
        let mut rig = Rig::new(115_200);
        rig.tick_us = 1_000;
        rig.home();
        for (dt, tension, estop, switch, stalled, jump, reg_index, value) in steps {
            let r = &REGISTERS[reg_index];
            let words = i32_to_words(value);
            let values = if r.kind.words() == 1 { &words[1..] } else { &words[..] };
            let pdu: Vec<u8> = [0x10u8]
                .into_iter()
                .chain(r.addr.to_be_bytes())
                .chain((values.len() as u16).to_be_bytes())
                .chain([2 * values.len() as u8])
                .chain(values.iter().flat_map(|v| v.to_be_bytes()))
                .collect();
            let reply = rig.send_raw(&frame(UNIT, &pdu));
            prop_assert!(parse_adu(&reply).is_ok());
            let hal = rig.hal();
            hal.tension_n = tension;
            hal.estop = estop;
            hal.switch_forced_closed = switch;
            hal.stalled = stalled;
            hal.encoder_offset = hal.encoder_offset.wrapping_add(jump);
            rig.run(dt % 200_000);
            rig.hal().now_us = rig.hal().now_us.saturating_add(dt);
            rig.ctl.poll();
        }
    }
}
