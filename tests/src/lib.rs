//! `freedrop-tests`: end-to-end tests across the crates live in `tests/`; this library is empty.
