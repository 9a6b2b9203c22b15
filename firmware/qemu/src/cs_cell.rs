//! [`CsCell`]: a value the interrupts and the main loop share, reached only inside a critical
//! section — what `Mutex<RefCell<T>>` gives, without `RefCell`'s borrow flag and its panic
//! (this build proves at link time that it has no panicking path: `freedrop-firmware`'s
//! `panic-proof`). What the flag checked at run time, each use states instead: it holds no
//! other reference into the same cell while its own lives.
use core::cell::UnsafeCell;
use critical_section::CriticalSection;

/// A value reached only inside a critical section.
pub struct CsCell<T>(UnsafeCell<T>);

// SAFETY: single core; the value is reached only inside a critical section (`get`), where no
// interrupt can run, and `get`'s contract rules out two references at once.
unsafe impl<T: Send> Sync for CsCell<T> {}

impl<T> CsCell<T> {
    /// A cell holding `v`.
    pub const fn new(v: T) -> Self {
        CsCell(UnsafeCell::new(v))
    }

    /// The value, for as long as the critical section lasts.
    ///
    /// # Safety
    /// No other reference from this cell may be alive while the returned one is: call it at
    /// most once per critical section (and not again in a closure that runs under it).
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn get<'cs>(&'cs self, _cs: CriticalSection<'cs>) -> &'cs mut T {
        // SAFETY: the caller's contract (above) and the critical section (no interrupt)
        unsafe { &mut *self.0.get() }
    }
}
