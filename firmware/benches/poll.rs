//! Cost of one `Controller::poll`: idle, while moving (profile + spool inverse), and
//! the poll that ends a frame and answers a 25-register read. Reported in ns and as a
//! ratio to CRC-16 over that 8-byte request, measured in the same run.
//!
//! `cargo bench -p formwork-firmware --bench poll`

use formwork_firmware::hal::{self, embedded_io, RECORD_LEN};
use formwork_firmware::{Config, Controller};
use formwork_shared::crc::crc16;
use formwork_shared::frame::{Request, Words, MAX_ADU};
use formwork_shared::registers::{self as reg, i32_to_words};
use formwork_shared::spool::{Drive, Spool};
use formwork_shared::state::ARM_KEY_VALUE;
use std::collections::VecDeque;
use std::hint::black_box;
use std::time::Instant;

#[derive(Default)]
struct Uart {
    rx: VecDeque<u8>,
    tx: Vec<u8>,
}

impl embedded_io::ErrorType for Uart {
    type Error = embedded_io::ErrorKind;
}

impl embedded_io::Read for Uart {
    fn read(&mut self, buf: &mut [u8]) -> Result<usize, Self::Error> {
        let n = buf.len().min(self.rx.len());
        for (slot, b) in buf.iter_mut().zip(self.rx.drain(..n)) {
            *slot = b;
        }
        Ok(n)
    }
}

impl embedded_io::ReadReady for Uart {
    fn read_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(!self.rx.is_empty())
    }
}

impl embedded_io::Write for Uart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
        self.tx.extend_from_slice(buf);
        Ok(buf.len())
    }
    fn flush(&mut self) -> Result<(), Self::Error> {
        Ok(())
    }
}

impl embedded_io::WriteReady for Uart {
    fn write_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(true)
    }
}

/// An ideal board: the motor follows, the encoder reads the motor, the switch closes
/// at step 20 000 of reeling in.
#[derive(Default)]
struct Board {
    now_us: u64,
    steps: i64,
    uart: Uart,
}

impl hal::Clock for Board {
    fn now_us(&mut self) -> u64 {
        self.now_us
    }
}
impl hal::Stepper for Board {
    fn set_enabled(&mut self, _: bool) {}
    fn move_to(&mut self, microsteps: i64) {
        self.steps = microsteps;
    }
}
impl hal::Encoder for Board {
    fn count(&mut self) -> i64 {
        self.steps
    }
}
impl hal::EndStop for Board {
    fn home_closed(&mut self) -> bool {
        self.steps >= 2_000
    }
}
impl hal::LoadCell for Board {
    fn tension_n(&mut self) -> f64 {
        50.0
    }
}
impl hal::EStop for Board {
    fn estop_active(&mut self) -> bool {
        false
    }
}
impl hal::Persist for Board {
    fn load(&mut self, _: usize, _: &mut [u8; RECORD_LEN]) -> bool {
        false
    }
    fn store(&mut self, _: usize, _: &[u8; RECORD_LEN]) {}
}
impl hal::Hal for Board {
    type Uart = Uart;
    fn uart(&mut self) -> &mut Uart {
        &mut self.uart
    }
}

fn frame(req: &Request<'_>) -> Vec<u8> {
    let mut buf = [0u8; MAX_ADU];
    let n = req.encode(1, &mut buf).expect("fits");
    buf[..n].to_vec()
}

/// Deliver a frame, wait out t3.5 and drop the reply.
fn send(ctl: &mut Controller<Board>, req: &Request<'_>) {
    for b in frame(req) {
        ctl.hal_mut().uart.rx.push_back(b);
        ctl.hal_mut().now_us += 100;
        ctl.poll();
    }
    for _ in 0..30 {
        ctl.hal_mut().now_us += 100;
        ctl.poll();
    }
    ctl.hal_mut().uart.tx.clear();
}

fn write_i32(ctl: &mut Controller<Board>, r: &reg::Register, v: i32) {
    let w = i32_to_words(v);
    send(
        ctl,
        &Request::WriteMultiple {
            addr: r.addr,
            values: Words::Values(&w),
        },
    );
}

fn controller() -> Controller<Board> {
    let spool = Spool::new(0.02, 0.03, 0.002, 10.0).expect("spool");
    let drive = Drive::new(spool, 3200).expect("drive");
    let config = Config {
        unit_id: 1,
        baud: 115_200,
        drive,
        encoder_counts_per_rev: 3200,
    };
    let mut ctl = Controller::new(Board::default(), config).expect("config");
    ctl.poll();
    send(
        &mut ctl,
        &Request::WriteSingle {
            addr: reg::WATCHDOG_TIMEOUT.addr,
            value: 60_000,
        },
    );
    send(
        &mut ctl,
        &Request::WriteSingle {
            addr: reg::COMMAND.addr,
            value: 1,
        },
    );
    while ctl.state() == formwork_shared::state::State::Homing {
        ctl.hal_mut().now_us += 1_000;
        ctl.poll();
    }
    ctl
}

/// Median ns per call of `f` over `rounds` rounds of `n` calls.
fn measure(rounds: usize, n: u32, mut f: impl FnMut()) -> f64 {
    let mut samples: Vec<f64> = (0..rounds)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_nanos() as f64 / f64::from(n)
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[rounds / 2]
}

fn main() {
    let read = frame(&Request::ReadHolding { addr: 0, count: 25 });
    let baseline = measure(21, 100_000, || {
        black_box(crc16(black_box(&read[..6])));
    });

    let mut ctl = controller();
    let idle = measure(21, 20_000, || {
        ctl.hal_mut().now_us += 100;
        ctl.poll();
    });

    send(
        &mut ctl,
        &Request::WriteSingle {
            addr: reg::ARM_TIMEOUT.addr,
            value: 60_000,
        },
    );
    send(
        &mut ctl,
        &Request::WriteSingle {
            addr: reg::ARM_KEY.addr,
            value: ARM_KEY_VALUE,
        },
    );
    write_i32(&mut ctl, &reg::TARGET_LENGTH, 1_900_000);
    let moving = measure(21, 20_000, || {
        ctl.hal_mut().now_us += 100;
        ctl.poll();
    });

    let mut answering = Vec::new();
    for _ in 0..2_001 {
        for &b in &read {
            ctl.hal_mut().uart.rx.push_back(b);
        }
        ctl.hal_mut().now_us += 100;
        ctl.poll();
        ctl.hal_mut().now_us += 2_000;
        let t = Instant::now();
        ctl.poll();
        answering.push(t.elapsed().as_nanos() as f64);
        ctl.hal_mut().uart.tx.clear();
    }
    answering.sort_by(f64::total_cmp);
    let answer = answering[answering.len() / 2];

    println!("crc16 over 6 bytes (baseline): {baseline:.1} ns");
    println!(
        "poll, idle in Ready:           {idle:.1} ns ({:.1}x baseline)",
        idle / baseline
    );
    println!(
        "poll, moving:                  {moving:.1} ns ({:.1}x baseline)",
        moving / baseline
    );
    println!(
        "poll, answering 25 registers:  {answer:.1} ns ({:.1}x baseline)",
        answer / baseline
    );
}
