//! The process's allocator: the system one, with large blocks on transparent huge pages.
//!
//! The engines' particle arrays are read at random, one cache line per particle per event, so
//! with 4 KiB pages nearly every read of a large system also misses the TLB. Blocks of at
//! least [`LARGE`] bytes are therefore aligned to 2 MiB and advised `MADV_HUGEPAGE` (Linux;
//! where transparent huge pages are off or "never", the advice does nothing): a gain for
//! large MD systems (docs/PERFORMANCE.md). Small blocks go to the system allocator unchanged.
//!
//! The binaries install it with `#[global_allocator] static A: HugePages = HugePages;`.

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks of at least this many bytes go on huge pages.
pub const LARGE: usize = 1 << 20;

/// The size of a transparent huge page on x86-64 and aarch64 (4 KiB base pages).
const HUGE_PAGE: usize = 2 << 20;

/// The system allocator, with blocks of at least [`LARGE`] bytes on huge pages.
pub struct HugePages;

/// The layout a block is really allocated with: large ones rounded up to whole huge pages
/// and aligned to one. Depends on the requested layout only, so `dealloc` finds it again.
fn actual(layout: Layout) -> Layout {
    if layout.size() < LARGE {
        return layout;
    }
    let size = layout.size().next_multiple_of(HUGE_PAGE);
    Layout::from_size_align(size, layout.align().max(HUGE_PAGE)).unwrap_or(layout)
}

/// Ask the kernel to back `[ptr, ptr + len)` by huge pages (a hint: errors are ignored).
fn advise(ptr: *mut u8, len: usize) {
    #[cfg(target_os = "linux")]
    // SAFETY: madvise only changes how the kernel backs this block, which we own; it reads
    // and writes no memory.
    unsafe {
        libc::madvise(ptr.cast(), len, libc::MADV_HUGEPAGE);
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (ptr, len);
}

/// A block for `layout` from `system` (given the actual layout), advised as huge pages if large.
fn allocate(layout: Layout, system: impl FnOnce(Layout) -> *mut u8) -> *mut u8 {
    let real = actual(layout);
    let ptr = system(real);
    if real != layout && !ptr.is_null() {
        advise(ptr, real.size());
    }
    ptr
}

// SAFETY: every block is allocated and freed by `System` with the same layout (`actual` of
// the layout the caller gives, which `GlobalAlloc` guarantees is the one it allocated with),
// and that layout is at least as large and as aligned as the one requested.
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: `actual` keeps a non-zero size (at least `layout`'s, which the caller ensures).
        allocate(layout, |real| unsafe { System.alloc(real) })
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        if actual(layout) == layout {
            // SAFETY: as in `alloc`.
            return unsafe { System.alloc_zeroed(layout) };
        }
        // Zeroed after the advice, so that the first touch faults in huge pages (the system's
        // zeroed allocation of an over-aligned block writes the zeros itself, before).
        // SAFETY: as in `alloc`; the block holds at least `layout.size()` bytes.
        unsafe {
            let ptr = self.alloc(layout);
            if !ptr.is_null() {
                std::ptr::write_bytes(ptr, 0, layout.size());
            }
            ptr
        }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: `ptr` came from `alloc` with this `layout`, hence from `System` with `actual`.
        unsafe { System.dealloc(ptr, actual(layout)) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: the caller guarantees `new_size`, rounded to the alignment, fits an isize.
        let new_layout = unsafe { Layout::from_size_align_unchecked(new_size, layout.align()) };
        if actual(layout) == layout && actual(new_layout) == new_layout {
            // SAFETY: both layouts are small, so the block is `System`'s with `layout`.
            return unsafe { System.realloc(ptr, layout, new_size) };
        }
        if actual(layout) == actual(new_layout) {
            // The same whole huge pages hold the new size.
            return ptr;
        }
        // SAFETY: a fresh block for the new layout; the old one is copied over and freed with
        // the layout it was allocated with.
        unsafe {
            let new = self.alloc(new_layout);
            if !new.is_null() {
                std::ptr::copy_nonoverlapping(ptr, new, layout.size().min(new_size));
                self.dealloc(ptr, layout);
            }
            new
        }
    }
}

/// The memory the system can give a new run without swapping, in bytes: `MemAvailable` of
/// /proc/meminfo (Linux; `None` elsewhere or if it cannot be read).
pub fn available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kib * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_blocks_are_whole_aligned_huge_pages_small_ones_unchanged() {
        let small = Layout::from_size_align(LARGE - 8, 8).unwrap();
        assert_eq!(actual(small), small);
        let large = Layout::from_size_align(LARGE + 8, 64).unwrap();
        let real = actual(large);
        assert_eq!(real.align(), HUGE_PAGE);
        assert_eq!(real.size() % HUGE_PAGE, 0);
        assert!(real.size() >= large.size() && real.size() < large.size() + HUGE_PAGE);
    }

    #[test]
    fn blocks_keep_their_contents_across_growth_from_small_to_large() {
        let a = HugePages;
        let layout = Layout::from_size_align(1024, 8).unwrap();
        // SAFETY: a non-zero layout; every pointer is used within the size it was given.
        unsafe {
            let p = a.alloc(layout);
            assert!(!p.is_null());
            for k in 0..1024 {
                *p.add(k) = k as u8;
            }
            let q = a.realloc(p, layout, 2 * LARGE);
            assert!(!q.is_null());
            assert_eq!(q as usize % HUGE_PAGE, 0);
            assert!((0..1024).all(|k| *q.add(k) == k as u8));
            let r = a.realloc(q, Layout::from_size_align(2 * LARGE, 8).unwrap(), 512);
            assert!((0..512).all(|k| *r.add(k) == k as u8));
            a.dealloc(r, Layout::from_size_align(512, 8).unwrap());
        }
    }
}
