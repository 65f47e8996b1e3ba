//! The firmware build's runtime (without std): the global allocator and the panic handler a
//! `no_std` static library must bring, forwarded to three functions the firmware defines (their
//! contracts are their doc comments, in the header too).

use core::alloc::{GlobalAlloc, Layout};
use core::ffi::{c_char, c_void};
use core::panic::PanicInfo;

extern "C" {
    /// Firmware builds only (without the `std` feature; the firmware defines it): `size` bytes
    /// aligned to `align` (a power of two), or NULL when out of memory (which ends in
    /// `exo_platform_panic`). Only `exo_init` allocates, and a controller frees only in
    /// `exo_drop`, so a bump allocator over a static arena serves.
    fn exo_platform_alloc(size: usize, align: usize) -> *mut c_void;
    /// Firmware builds only (the firmware defines it): gives back a block `exo_platform_alloc`
    /// returned, with its size and alignment (a bump allocator may ignore it).
    fn exo_platform_free(ptr: *mut c_void, size: usize, align: usize);
    /// Firmware builds only (the firmware defines it): a Rust panic happened at `file`
    /// (`file_len` bytes, not NUL-terminated) line `line`. None is expected (the library code
    /// is panic-free by its lints); it must not return: put the drives in their safe state and
    /// reset.
    fn exo_platform_panic(file: *const c_char, file_len: usize, line: u32) -> !;
}

/// The global allocator: the firmware's.
struct Platform;

unsafe impl GlobalAlloc for Platform {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: the firmware's function, of the contract above.
        unsafe { exo_platform_alloc(layout.size(), layout.align()).cast() }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` with this layout.
        unsafe { exo_platform_free(ptr.cast(), layout.size(), layout.align()) }
    }
}

#[global_allocator]
static ALLOCATOR: Platform = Platform;

#[panic_handler]
fn panic(info: &PanicInfo<'_>) -> ! {
    let (file, line) = info.location().map_or(("", 0), |l| (l.file(), l.line()));
    // SAFETY: the firmware's function; it does not return.
    unsafe { exo_platform_panic(file.as_ptr().cast(), file.len(), line) }
}
