//! Controller tests on a mock HAL with a simulated clock.

mod mock;

mod framing;
mod functions;
mod random;
mod safety;
mod states;
