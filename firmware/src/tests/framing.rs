//! RTU framing by silence at 9600 and 115 200 baud.

use super::mock::{Rig, UNIT};
use formwork_shared::frame::{parse_adu, Request, Response, MAX_ADU};
use formwork_shared::registers as reg;

fn read_state_frame() -> ([u8; MAX_ADU], usize) {
    let mut buf = [0u8; MAX_ADU];
    let n = Request::ReadInput {
        addr: reg::STATE.addr,
        count: 1,
    }
    .encode(UNIT, &mut buf)
    .unwrap();
    (buf, n)
}

fn answers(baud: u32) {
    let mut rig = Rig::new(baud);
    let (buf, n) = read_state_frame();
    let reply = rig.send_raw(&buf[..n]);
    let adu = parse_adu(&reply).expect("reply");
    match Response::parse(adu.pdu).unwrap() {
        Response::Registers { words, .. } => assert_eq!(words.get(0), Some(1)),
        other => panic!("unexpected {other:?}"),
    }
}

#[test]
fn a_well_timed_frame_is_answered_at_9600_and_115200_baud() {
    answers(9_600);
    answers(115_200);
}

/// A gap over t1.5 inside a frame discards it; a gap just under it does not.
fn gap_inside_a_frame(baud: u32, t1_5_us: u64) {
    let (buf, n) = read_state_frame();
    let mut rig = Rig::new(baud);
    rig.tick_us = 10;
    // The extra delay before a character is the silence in front of it.
    let under = t1_5_us - 20;
    assert!(!rig.send_raw_with_gap(&buf[..n], 3, under).is_empty());
    let over = t1_5_us + 20;
    assert!(rig.send_raw_with_gap(&buf[..n], 3, over).is_empty());
    assert_eq!(rig.ctl.counters().bus_comm_error, 1);
    // The next well-formed frame is served again.
    assert!(!rig.send_raw(&buf[..n]).is_empty());
}

#[test]
fn a_gap_over_one_and_a_half_characters_discards_the_frame_at_9600() {
    gap_inside_a_frame(9_600, 1_719);
}

#[test]
fn a_gap_over_750us_discards_the_frame_at_115200() {
    gap_inside_a_frame(115_200, 750);
}

/// Two frames back to back with less than t3.5 between them run together into one
/// (bad) frame; with t3.5 between them both are answered.
#[test]
fn frames_need_three_and_a_half_characters_of_silence_between_them() {
    let (buf, n) = read_state_frame();
    let mut rig = Rig::new(9_600);
    rig.tick_us = 10;
    let mut two = std::vec::Vec::new();
    two.extend_from_slice(&buf[..n]);
    two.extend_from_slice(&buf[..n]);
    let reply = rig.send_raw_with_gap(&two, n, 1_500);
    assert!(reply.is_empty());
    let replies = {
        let mut r = rig.send_raw(&buf[..n]);
        r.extend(rig.send_raw(&buf[..n]));
        r
    };
    assert_eq!(replies.len(), 2 * 7);
}

#[test]
fn bad_crc_and_other_units_get_silence_and_counters() {
    let mut rig = Rig::new(115_200);
    let (mut buf, n) = read_state_frame();
    buf[3] ^= 0x40;
    assert!(rig.send_raw(&buf[..n]).is_empty());
    let mut other = [0u8; MAX_ADU];
    let m = Request::ReadInput { addr: 0, count: 1 }
        .encode(UNIT + 1, &mut other)
        .unwrap();
    assert!(rig.send_raw(&other[..m]).is_empty());
    assert!(rig.send_raw(&[0x01]).is_empty());
    let c = rig.ctl.counters();
    assert_eq!(c.bus_comm_error, 2);
    assert_eq!(c.bus_message, 1);
    assert_eq!(c.server_message, 0);
}

#[test]
fn an_overlong_frame_overruns_and_is_dropped() {
    let mut rig = Rig::new(115_200);
    let junk = [0x05u8; MAX_ADU + 10];
    assert!(rig.send_raw(&junk).is_empty());
    assert_eq!(rig.ctl.counters().bus_char_overrun, 1);
}
