//! Cross-crate end-to-end and hardware-in-the-loop tests live in `tests/tests/`.
