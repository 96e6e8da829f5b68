use super::*;
use proptest::prelude::*;

fn encode_req(unit: u8, req: &Request<'_>) -> ([u8; MAX_ADU], usize) {
    let mut buf = [0u8; MAX_ADU];
    let n = req.encode(unit, &mut buf).expect("fits");
    (buf, n)
}

/// The specification's example request, byte for byte.
#[test]
fn read_request_matches_the_specification_bytes() {
    let (buf, n) = encode_req(1, &Request::ReadHolding { addr: 0, count: 2 });
    assert_eq!(&buf[..n], &[0x01, 0x03, 0x00, 0x00, 0x00, 0x02, 0xC4, 0x0B]);
}

#[test]
fn every_request_round_trips() {
    let values = [0x1234, 0xFFFF, 0x0000];
    let echo = [0xA537];
    let reqs = [
        Request::ReadHolding {
            addr: 0x10,
            count: 125,
        },
        Request::ReadInput {
            addr: 0x0100,
            count: 1,
        },
        Request::WriteSingle {
            addr: 0x0116,
            value: 3,
        },
        Request::WriteMultiple {
            addr: 0x0118,
            values: Words::Values(&values),
        },
        Request::Diagnostics {
            sub: diag::RETURN_QUERY_DATA,
            data: Words::Values(&echo),
        },
        Request::ReadDeviceId { code: 1, object: 0 },
    ];
    for req in reqs {
        let (buf, n) = encode_req(7, &req);
        let adu = parse_adu(&buf[..n]).expect("valid frame");
        assert_eq!(adu.unit, 7);
        let back = Request::parse(adu.pdu).expect("valid request");
        assert_eq!(back.function(), req.function());
        match (back, req) {
            (
                Request::WriteMultiple { addr: a, values: v },
                Request::WriteMultiple { addr: b, values: w },
            )
            | (
                Request::Diagnostics { sub: a, data: v },
                Request::Diagnostics { sub: b, data: w },
            ) => {
                assert_eq!(a, b);
                assert!(v.iter().eq(w.iter()));
            }
            (back, req) => assert_eq!(back, req),
        }
    }
}

#[test]
fn malformed_requests_get_the_prescribed_exception() {
    use Exception::*;
    let cases: [(&[u8], Exception); 12] = [
        (&[0x03, 0, 0, 0], IllegalDataValue),
        (&[0x03, 0, 0, 0, 0], IllegalDataValue),
        (&[0x04, 0, 0, 0, 126], IllegalDataValue),
        (&[0x06, 0, 1, 0], IllegalDataValue),
        (&[0x10, 0, 0, 0, 1, 2, 0], IllegalDataValue),
        (&[0x10, 0, 0, 0, 2, 2, 0, 1], IllegalDataValue),
        (&[0x10, 0, 0, 0, 0, 0], IllegalDataValue),
        (&[0x08, 0, 0, 1], IllegalDataValue),
        (&[0x2B, 0x0D, 1, 0], IllegalFunction),
        (&[0x2B, 0x0E, 5, 0], IllegalDataValue),
        (&[0x01, 0, 0, 0, 1], IllegalFunction),
        (&[], IllegalFunction),
    ];
    for (pdu, exc) in cases {
        assert_eq!(Request::parse(pdu), Err(exc), "{pdu:02X?}");
    }
}

#[test]
fn every_response_round_trips() {
    let words = [1, 2, 0xBEEF];
    let objects = DeviceObjects::from_raw(&[0, 3, b'a', b'b', b'c', 1, 1, b'x']);
    let resps = [
        Response::Registers {
            function: function::READ_INPUT,
            words: Words::Values(&words),
        },
        Response::WriteSingle {
            addr: 0x0115,
            value: 500,
        },
        Response::WriteMultiple {
            addr: 0x0102,
            count: 4,
        },
        Response::Diagnostics {
            sub: diag::BUS_MESSAGE_COUNT,
            data: Words::Values(&words[..1]),
        },
        Response::DeviceId {
            code: 1,
            conformity: 0x81,
            more_follows: 0,
            next_object: 0,
            count: 2,
            objects,
        },
        Response::Exception {
            function: 0x06,
            code: 4,
        },
    ];
    for resp in resps {
        let mut buf = [0u8; MAX_ADU];
        let n = resp.encode(9, &mut buf).expect("fits");
        let adu = parse_adu(&buf[..n]).expect("valid frame");
        let back = Response::parse(adu.pdu).expect("valid response");
        match (back, resp) {
            (
                Response::Registers {
                    function: f,
                    words: a,
                },
                Response::Registers {
                    function: g,
                    words: b,
                },
            ) => {
                assert_eq!(f, g);
                assert!(a.iter().eq(b.iter()));
            }
            (
                Response::Diagnostics { sub: f, data: a },
                Response::Diagnostics { sub: g, data: b },
            ) => {
                assert_eq!(f, g);
                assert!(a.iter().eq(b.iter()));
            }
            (
                Response::DeviceId {
                    objects: a, count, ..
                },
                Response::DeviceId { .. },
            ) => {
                assert_eq!(count, 2);
                let mut it = a.iter();
                assert_eq!(it.next(), Some((0, &b"abc"[..])));
                assert_eq!(it.next(), Some((1, &b"x"[..])));
                assert_eq!(it.next(), None);
            }
            (back, resp) => assert_eq!(back, resp),
        }
    }
}

#[test]
fn oversized_frames_do_not_encode() {
    let big = [0u16; 123];
    let mut buf = [0u8; MAX_ADU];
    let req = Request::WriteMultiple {
        addr: 0,
        values: Words::Values(&big),
    };
    assert!(req.encode(1, &mut buf).is_ok());
    let mut small = [0u8; 10];
    assert_eq!(req.encode(1, &mut small), Err(Overflow));
    let huge = [0u16; 200];
    let req = Request::WriteMultiple {
        addr: 0,
        values: Words::Values(&huge),
    };
    assert_eq!(req.encode(1, &mut buf), Err(Overflow));
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    /// Decoding arbitrary bytes never panics, at any layer.
    #[test]
    fn decoding_random_bytes_never_panics(bytes in proptest::collection::vec(any::<u8>(), 0..300)) {
        let _ = Request::parse(&bytes);
        let _ = Response::parse(&bytes);
        if let Ok(adu) = parse_adu(&bytes) {
            let _ = Request::parse(adu.pdu);
            let _ = Response::parse(adu.pdu);
        }
    }

    /// A corrupted valid frame (1..=16 flipped bits in one burst) never passes the CRC.
    #[test]
    fn corrupted_frames_fail_the_crc(
        addr in any::<u16>(), count in 1u16..=125, unit in any::<u8>(),
        at in 0usize..64, burst in 1u16..=u16::MAX,
    ) {
        let (mut buf, n) = encode_req(unit, &Request::ReadHolding { addr, count });
        // The 24-bit window that holds the shifted burst lies inside the frame.
        let bit = at % (8 * (n - 2));
        let (byte, shift) = (bit / 8, bit % 8);
        let flip = u32::from(burst) << shift;
        buf[byte] ^= flip as u8;
        buf[byte + 1] ^= (flip >> 8) as u8;
        buf[byte + 2] ^= (flip >> 16) as u8;
        prop_assert_eq!(parse_adu(&buf[..n]), Err(FrameError::BadCrc));
    }
}

/// Published example frames (the Simply Modbus reference pages), byte for byte,
/// as an independent check of field order and CRC byte order.
#[test]
fn published_example_frames_encode_identically() {
    let values = [0x000A, 0x0102];
    let cases: [(Request<'_>, &[u8]); 3] = [
        (
            Request::ReadHolding {
                addr: 0x006B,
                count: 3,
            },
            &[0x11, 0x03, 0x00, 0x6B, 0x00, 0x03, 0x76, 0x87],
        ),
        (
            Request::WriteSingle {
                addr: 0x0001,
                value: 0x0003,
            },
            &[0x11, 0x06, 0x00, 0x01, 0x00, 0x03, 0x9A, 0x9B],
        ),
        (
            Request::WriteMultiple {
                addr: 0x0001,
                values: Words::Values(&values),
            },
            &[
                0x11, 0x10, 0x00, 0x01, 0x00, 0x02, 0x04, 0x00, 0x0A, 0x01, 0x02, 0xC6, 0xF0,
            ],
        ),
    ];
    for (req, bytes) in cases {
        let (buf, n) = encode_req(0x11, &req);
        assert_eq!(&buf[..n], bytes, "{req:?}");
    }
    let words = [0xAE41, 0x5652, 0x4340];
    let resp = Response::Registers {
        function: 0x03,
        words: Words::Values(&words),
    };
    let mut buf = [0u8; MAX_ADU];
    let n = resp.encode(0x11, &mut buf).unwrap();
    assert_eq!(
        &buf[..n],
        &[0x11, 0x03, 0x06, 0xAE, 0x41, 0x56, 0x52, 0x43, 0x40, 0x49, 0xAD]
    );
}
