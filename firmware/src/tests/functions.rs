//! Each function code and each exception, and broadcast.

use super::mock::{Rig, UNIT};
use crate::FIRMWARE_VERSION;
use formwork_shared::frame::{diag, Request, Response, Words, BROADCAST};
use formwork_shared::registers::{self as reg, i32_to_words, REGISTERS};
use formwork_shared::state::{Command, State};

fn exception(pdu: &[u8]) -> Option<(u8, u8)> {
    (pdu[0] & 0x80 != 0).then(|| (pdu[0] & 0x7F, pdu[1]))
}

#[test]
fn fc03_and_fc04_read_the_whole_map_alike() {
    let mut rig = Rig::new(115_200);
    for count_from in [(0x0000, 0x19), (0x0100, 0x1C)] {
        let (addr, count) = count_from;
        let a = rig.call(&Request::ReadHolding { addr, count });
        let b = rig.call(&Request::ReadInput { addr, count });
        assert_eq!(a[0], 0x03);
        assert_eq!(b[0], 0x04);
        assert_eq!(usize::from(a[1]), 2 * usize::from(count));
        assert_eq!(a[1..], b[1..]);
    }
    assert_eq!(
        rig.read(&reg::PROTOCOL_VERSION),
        i32::from(reg::PROTOCOL_REVISION)
    );
    assert_eq!(
        rig.read(&reg::FIRMWARE_VERSION),
        i32::from(FIRMWARE_VERSION)
    );
    assert_eq!(rig.read(&reg::BOOT_COUNT), 1);
    for r in REGISTERS
        .iter()
        .filter(|r| r.access == reg::Access::ReadWrite)
    {
        assert_eq!(rig.read(r), r.default, "{}", r.name);
    }
}

#[test]
fn fc06_and_fc16_write_and_read_back() {
    let mut rig = Rig::new(115_200);
    assert_eq!(rig.write(&reg::WATCHDOG_TIMEOUT, 250), Ok(()));
    assert_eq!(rig.read(&reg::WATCHDOG_TIMEOUT), 250);
    assert_eq!(rig.write(&reg::PLAN_ID, -123_456_789), Ok(()));
    assert_eq!(rig.read(&reg::PLAN_ID), -123_456_789);
    // One FC 16 across several registers, i32 and u16 mixed.
    let mut words = std::vec::Vec::new();
    for v in [30_000, 60_000, 150_000] {
        words.extend(i32_to_words(v));
    }
    let pdu = rig.call(&Request::WriteMultiple {
        addr: reg::MAX_VELOCITY.addr,
        values: Words::Values(&words),
    });
    assert_eq!(pdu, [0x10, 0x01, 0x02, 0x00, 0x06]);
    assert_eq!(rig.read(&reg::MAX_ACCEL), 60_000);
    assert_eq!(rig.read(&reg::STOP_DECEL), 150_000);
}

#[test]
fn exception_01_for_unsupported_functions_and_sub_functions() {
    let mut rig = Rig::new(115_200);
    let pdu = rig.call(&Request::Diagnostics {
        sub: 0x0001,
        data: Words::Values(&[0]),
    });
    assert_eq!(exception(&pdu), Some((0x08, 1)));
    // FC 01 (read coils) is not served.
    let mut buf = [0u8; 16];
    let n = formwork_shared::frame::AduWriter::new(&mut buf, UNIT)
        .u8(0x01)
        .u16(0)
        .u16(1)
        .finish()
        .unwrap();
    let reply = rig.send_raw(&buf[..n]);
    assert_eq!(&reply[1..3], &[0x81, 0x01]);
    assert_eq!(rig.ctl.counters().bus_exception, 2);
}

#[test]
fn exception_02_for_unmapped_split_and_read_only_addresses() {
    let mut rig = Rig::new(115_200);
    let cases = [
        Request::ReadHolding {
            addr: 0x0019,
            count: 1,
        },
        Request::ReadHolding {
            addr: 0x0018,
            count: 2,
        },
        Request::ReadHolding {
            addr: reg::UPTIME.addr + 1,
            count: 1,
        },
        Request::ReadInput {
            addr: reg::UPTIME.addr,
            count: 1,
        },
        Request::WriteSingle {
            addr: reg::TARGET_LENGTH.addr,
            value: 0,
        },
        Request::WriteSingle {
            addr: reg::STATE.addr,
            value: 3,
        },
        Request::WriteSingle {
            addr: 0x8000,
            value: 0,
        },
        Request::WriteMultiple {
            addr: reg::ARM_REMAINING.addr,
            values: Words::Values(&[0]),
        },
        Request::ReadDeviceId { code: 4, object: 3 },
        Request::ReadDeviceId { code: 2, object: 0 },
    ];
    for req in cases {
        let pdu = rig.call(&req);
        assert_eq!(exception(&pdu), Some((req.function(), 2)), "{req:?}");
    }
}

#[test]
fn exception_03_for_malformed_requests_and_out_of_range_values() {
    let mut rig = Rig::new(115_200);
    let cases = [
        Request::ReadHolding { addr: 0, count: 0 },
        Request::WriteSingle {
            addr: reg::WATCHDOG_TIMEOUT.addr,
            value: 10,
        },
        Request::WriteSingle {
            addr: reg::COMMAND.addr,
            value: 9,
        },
        Request::WriteSingle {
            addr: reg::ARM_KEY.addr,
            value: 0x1234,
        },
        // Travel beyond the 10 m cord.
        Request::WriteMultiple {
            addr: reg::TRAVEL_MAX.addr,
            values: Words::Values(&i32_to_words(20_000_000)),
        },
        // Home length above the short travel limit.
        Request::WriteMultiple {
            addr: reg::HOME_LENGTH.addr,
            values: Words::Values(&i32_to_words(150_000)),
        },
        Request::Diagnostics {
            sub: diag::BUS_MESSAGE_COUNT,
            data: Words::Values(&[1]),
        },
    ];
    for req in cases {
        let pdu = rig.call(&req);
        assert_eq!(exception(&pdu), Some((req.function(), 3)), "{req:?}");
    }
    assert_eq!(rig.read(&reg::HOME_LENGTH), reg::HOME_LENGTH.default);
}

#[test]
fn exceptions_04_and_06_refuse_what_the_state_forbids() {
    let mut rig = Rig::new(115_200);
    // Not homed: arming and moving are refused.
    assert_eq!(rig.write(&reg::ARM_KEY, 0xA55A), Err(4));
    assert_eq!(rig.write(&reg::TARGET_LENGTH, 500_000), Err(4));
    assert_eq!(rig.command(Command::Home), Ok(()));
    assert_eq!(rig.state(), State::Homing);
    // Busy while homing.
    assert_eq!(rig.command(Command::Home), Err(6));
    assert_eq!(rig.write(&reg::TRAVEL_MAX, 1_000_000), Err(6));
    assert_eq!(rig.ctl.counters().server_busy, 2);
}

#[test]
fn fc08_echoes_and_reports_the_counters() {
    let mut rig = Rig::new(115_200);
    let pdu = rig.call(&Request::Diagnostics {
        sub: diag::RETURN_QUERY_DATA,
        data: Words::Values(&[0xA537, 0x1234]),
    });
    assert_eq!(pdu, [0x08, 0x00, 0x00, 0xA5, 0x37, 0x12, 0x34]);
    rig.transact(UNIT + 3, &Request::ReadHolding { addr: 0, count: 1 });
    let count = |rig: &mut Rig, sub| {
        let pdu = rig.call(&Request::Diagnostics {
            sub,
            data: Words::Values(&[0]),
        });
        u16::from_be_bytes([pdu[3], pdu[4]])
    };
    // Frames so far: echo, foreign unit, and each counter query itself.
    assert_eq!(count(&mut rig, diag::BUS_MESSAGE_COUNT), 3);
    assert_eq!(count(&mut rig, diag::SERVER_MESSAGE_COUNT), 3);
    assert_eq!(count(&mut rig, diag::BUS_COMM_ERROR_COUNT), 0);
    assert_eq!(count(&mut rig, diag::CLEAR_COUNTERS), 0);
    assert_eq!(count(&mut rig, diag::BUS_MESSAGE_COUNT), 1);
    for sub in [
        diag::BUS_EXCEPTION_COUNT,
        diag::SERVER_NO_RESPONSE_COUNT,
        diag::SERVER_NAK_COUNT,
        diag::SERVER_BUSY_COUNT,
        diag::BUS_CHARACTER_OVERRUN_COUNT,
    ] {
        assert_eq!(count(&mut rig, sub), 0);
    }
}

#[test]
fn fc43_14_identifies_vendor_product_and_version() {
    let mut rig = Rig::new(115_200);
    let pdu = rig.call(&Request::ReadDeviceId { code: 1, object: 0 });
    let Ok(Response::DeviceId {
        conformity,
        count,
        objects,
        ..
    }) = Response::parse(&pdu)
    else {
        panic!("not a device id response: {pdu:02X?}");
    };
    assert_eq!((conformity, count), (0x81, 3));
    let objs: std::vec::Vec<_> = objects.iter().collect();
    assert_eq!(objs[0], (0, &b"formwork"[..]));
    assert_eq!(objs[1], (1, &b"formwork-winch"[..]));
    assert_eq!(objs[2], (2, env!("CARGO_PKG_VERSION").as_bytes()));
    let pdu = rig.call(&Request::ReadDeviceId { code: 4, object: 1 });
    let Ok(Response::DeviceId { count, objects, .. }) = Response::parse(&pdu) else {
        panic!("not a device id response");
    };
    assert_eq!(count, 1);
    assert_eq!(objects.iter().next(), Some((1, &b"formwork-winch"[..])));
    // A stream starting at an unknown object restarts at 0.
    let pdu = rig.call(&Request::ReadDeviceId { code: 1, object: 9 });
    assert!(matches!(
        Response::parse(&pdu),
        Ok(Response::DeviceId { count: 3, .. })
    ));
}

#[test]
fn broadcast_executes_writes_and_never_replies() {
    let mut rig = Rig::new(115_200);
    let words = i32_to_words(42);
    let reply = rig.transact(
        BROADCAST,
        &Request::WriteMultiple {
            addr: reg::PLAN_ID.addr,
            values: Words::Values(&words),
        },
    );
    assert!(reply.is_empty());
    assert!(rig
        .transact(BROADCAST, &Request::ReadHolding { addr: 0, count: 1 })
        .is_empty());
    // A refused broadcast write stays silent too.
    assert!(rig
        .transact(
            BROADCAST,
            &Request::WriteSingle {
                addr: reg::STATE.addr,
                value: 1
            }
        )
        .is_empty());
    assert_eq!(rig.read(&reg::PLAN_ID), 42);
    assert_eq!(rig.ctl.counters().server_no_response, 3);
}
