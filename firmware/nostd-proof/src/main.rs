//! A bare-metal-shaped board that runs the controller, compiled without std.
#![no_std]
#![no_main]

use core::panic::PanicInfo;
use formwork_firmware::hal::{self, embedded_io, RECORD_LEN};
use formwork_firmware::{Config, Controller};
use formwork_shared::spool::{Drive, Spool};

/// A board whose peripherals are fixed values: enough to instantiate every generic.
struct Board {
    clock_us: u64,
    uart: Uart,
}

struct Uart;

impl embedded_io::ErrorType for Uart {
    type Error = embedded_io::ErrorKind;
}

impl embedded_io::Read for Uart {
    fn read(&mut self, _buf: &mut [u8]) -> Result<usize, Self::Error> {
        Ok(0)
    }
}

impl embedded_io::ReadReady for Uart {
    fn read_ready(&mut self) -> Result<bool, Self::Error> {
        Ok(false)
    }
}

impl embedded_io::Write for Uart {
    fn write(&mut self, buf: &[u8]) -> Result<usize, Self::Error> {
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

impl hal::Clock for Board {
    fn now_us(&mut self) -> u64 {
        self.clock_us += 100;
        self.clock_us
    }
}

impl hal::Stepper for Board {
    fn set_enabled(&mut self, _enabled: bool) {}
    fn move_to(&mut self, _microsteps: i64) {}
}

impl hal::Encoder for Board {
    fn count(&mut self) -> i64 {
        0
    }
}

impl hal::EndStop for Board {
    fn home_closed(&mut self) -> bool {
        false
    }
}

impl hal::LoadCell for Board {
    fn tension_n(&mut self) -> f64 {
        0.0
    }
}

impl hal::EStop for Board {
    fn estop_active(&mut self) -> bool {
        false
    }
}

impl hal::Persist for Board {
    fn load(&mut self, _slot: usize, _record: &mut [u8; RECORD_LEN]) -> bool {
        false
    }
    fn store(&mut self, _slot: usize, _record: &[u8; RECORD_LEN]) {}
}

impl hal::Hal for Board {
    type Uart = Uart;
    fn uart(&mut self) -> &mut Uart {
        &mut self.uart
    }
}

#[no_mangle]
pub extern "C" fn main() -> ! {
    let (Ok(spool), board) = (Spool::new(0.02, 0.03, 0.002, 10.0), Board { clock_us: 0, uart: Uart }) else {
        halt()
    };
    let Ok(drive) = Drive::new(spool, 3200) else { halt() };
    let config = Config { unit_id: 1, baud: 115_200, drive, encoder_counts_per_rev: 4096 };
    let Ok(mut controller) = Controller::new(board, config) else { halt() };
    loop {
        controller.poll();
    }
}

fn halt() -> ! {
    loop {
        core::hint::spin_loop();
    }
}

#[panic_handler]
fn panic(_: &PanicInfo) -> ! {
    halt()
}
