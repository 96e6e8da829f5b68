//! The bus against a scripted controller on the other end of a pseudo-terminal: what
//! the host takes for a reply, and what it retries.

use formwork_shared::frame::{AduWriter, MAX_ADU};
use formwork_shared::registers as reg;
use tokio::io::{AsyncReadExt, AsyncWriteExt};
use tokio_serial::{SerialPort, SerialStream};

use super::{Bus, BusError};
use crate::description::{BusConfig, ClientConfig, Parity};

/// A bus on one end of a fresh pseudo-terminal, and the other end (the "controller").
/// The host's end is kept open alongside, so the pair lives as long as the test.
fn pair(retries: u32) -> (Bus, SerialStream, SerialStream) {
    let (peer, host_end) = SerialStream::pair().expect("pseudo-terminal");
    let path = host_end.name().expect("pseudo-terminal path");
    let line = BusConfig {
        baud: 115_200,
        parity: Parity::None,
        stop_bits: None,
    };
    let cfg = ClientConfig {
        retries,
        ..ClientConfig::default()
    };
    let bus = Bus::open(&path, &line, &cfg).expect("open the bus");
    (bus, peer, host_end)
}

/// An FC 03 reply of `unit` carrying `words`.
fn read_reply(unit: u8, words: &[u16]) -> Vec<u8> {
    let mut buf = [0u8; MAX_ADU];
    let mut w = AduWriter::new(&mut buf, unit);
    w.u8(3).u8(2 * words.len() as u8);
    for &x in words {
        w.u16(x);
    }
    let n = w.finish().expect("reply fits");
    buf[..n].to_vec()
}

/// Read one FC 03 request (8 bytes) as the controller; its start address.
async fn read_request(peer: &mut SerialStream) -> u16 {
    let mut req = [0u8; 8];
    peer.read_exact(&mut req).await.expect("request");
    assert_eq!(req[1], 3, "an FC 03 request: {req:02x?}");
    u16::from_be_bytes([req[2], req[3]])
}

/// Run a scripted exchange; a host that takes the wrong reply leaves the controller
/// waiting for a request that never comes, which fails here instead of hanging.
async fn bounded(exchange: impl std::future::Future<Output = ()>) {
    tokio::time::timeout(std::time::Duration::from_secs(5), exchange)
        .await
        .expect("the exchange ends");
}

#[tokio::test]
async fn a_reply_that_comes_after_its_timeout_is_not_taken_for_the_next_answer() {
    bounded(late_reply()).await;
}

async fn late_reply() {
    let (mut bus, mut peer, _host_end) = pair(0);
    // The controller reads the request for the plan id and answers only once the
    // host has given up on it.
    let (first, addr) = tokio::join!(
        bus.read_range(1, &reg::PLAN_ID, &reg::PLAN_ID),
        read_request(&mut peer)
    );
    assert_eq!(addr, reg::PLAN_ID.addr);
    assert!(matches!(first, Err(BusError::NoReply { .. })), "{first:?}");
    let late = [0x5EED, 0xF00D];
    peer.write_all(&read_reply(1, &late)).await.unwrap();
    peer.flush().await.unwrap();
    // The late reply is waiting in the host's port when it asks for the target: a
    // two-register read too, so only the discard before the request tells them apart.
    tokio::time::sleep(std::time::Duration::from_millis(20)).await;
    let target = [0x0001, 0x2345];
    let (second, ()) = tokio::join!(
        bus.read_range(1, &reg::TARGET_LENGTH, &reg::TARGET_LENGTH),
        async {
            assert_eq!(read_request(&mut peer).await, reg::TARGET_LENGTH.addr);
            peer.write_all(&read_reply(1, &target)).await.unwrap();
        }
    );
    assert_eq!(second.expect("the target's own reply"), target);
    assert_eq!(bus.stats().bad_replies, 0, "{:?}", bus.stats());
}

#[tokio::test]
async fn a_reply_of_the_wrong_size_is_retried() {
    bounded(wrong_size()).await;
}

async fn wrong_size() {
    let (mut bus, mut peer, _host_end) = pair(1);
    let (read, ()) = tokio::join!(bus.read_range(1, &reg::PLAN_ID, &reg::PLAN_ID), async {
        read_request(&mut peer).await;
        peer.write_all(&read_reply(1, &[1, 2, 3])).await.unwrap();
        read_request(&mut peer).await;
        peer.write_all(&read_reply(1, &[4, 5])).await.unwrap();
    });
    assert_eq!(read.expect("the retry's reply"), [4, 5]);
    let stats = bus.stats();
    assert_eq!((stats.attempts, stats.bad_replies), (2, 1), "{stats:?}");
}
