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
use std::path::Path;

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

/// What bounds the memory a process can still allocate.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Bound {
    /// The machine's free memory (`MemAvailable` of /proc/meminfo).
    Machine,
    /// The process's address-space limit (`ulimit -v`, RLIMIT_AS), less its virtual size.
    AddressSpace,
    /// The process's data-segment limit (`ulimit -d`, RLIMIT_DATA), less its data size.
    Data,
    /// The memory limit of the process's cgroup (`memory.max`, or `memory.limit_in_bytes`
    /// in cgroup v1), less its usage.
    Cgroup,
}

impl Bound {
    /// How an error message names it.
    pub fn describe(self) -> &'static str {
        match self {
            Bound::Machine => "the machine's free memory (MemAvailable)",
            Bound::AddressSpace => "the process's address-space limit (ulimit -v)",
            Bound::Data => "the process's data-size limit (ulimit -d)",
            Bound::Cgroup => "the memory limit of the process's cgroup (memory.max)",
        }
    }
}

/// The memory this process can still allocate, in bytes, and the tightest of the limits that
/// sets it: the machine's free memory, `ulimit -v` and `ulimit -d` (less what the process
/// already maps), and its cgroup's limit (less its usage). Every limit that is set is read,
/// and the smallest room wins. `None` where none can be read (not Linux).
///
/// The address-space limit also counts what a run maps without touching: every worker
/// thread's stack and its allocator arena (glibc reserves 64 MiB an arena), so `threads`
/// workers cost [`THREAD_RESERVE`] each against it.
pub fn headroom(threads: usize) -> Option<(u64, Bound)> {
    let reserve = THREAD_RESERVE * (threads as u64 + 1);
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let rooms = [
        (machine_available(), Bound::Machine),
        (
            rlimit_room(libc::RLIMIT_AS, status_kib(&status, "VmSize:"), reserve),
            Bound::AddressSpace,
        ),
        (
            rlimit_room(libc::RLIMIT_DATA, status_kib(&status, "VmData:"), reserve),
            Bound::Data,
        ),
        (cgroup_room(), Bound::Cgroup),
    ];
    rooms
        .into_iter()
        .filter_map(|(room, bound)| room.map(|r| (r, bound)))
        .min_by_key(|&(room, _)| room)
}

/// What each worker thread maps that an address-space limit counts: a stack (8 MiB at most)
/// and a malloc arena (64 MiB on 64-bit glibc).
pub const THREAD_RESERVE: u64 = 72 << 20;

/// `MemAvailable` of /proc/meminfo, in bytes.
fn machine_available() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    status_kib(&text, "MemAvailable:").map(|kib| kib * 1024)
}

/// A `Key:   123 kB` line of /proc files, in kB.
fn status_kib(text: &str, key: &str) -> Option<u64> {
    let line = text.lines().find(|l| l.starts_with(key))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

/// The room under a soft resource limit, given what the process already uses (kB) and a
/// reserve; `None` if the limit is not set.
fn rlimit_room(resource: libc::__rlimit_resource_t, used_kib: Option<u64>, reserve: u64) -> Option<u64> {
    let mut limit = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: getrlimit writes the one struct it is given.
    if unsafe { libc::getrlimit(resource, &mut limit) } != 0 || limit.rlim_cur == libc::RLIM_INFINITY {
        return None;
    }
    let used = used_kib.unwrap_or(0) * 1024 + reserve;
    Some(limit.rlim_cur.saturating_sub(used))
}

/// The room under the memory limit of this process's cgroup (v2: `memory.max` less
/// `memory.current` of its folder and of every folder above it; v1: `memory.limit_in_bytes`
/// less `memory.usage_in_bytes`); `None` without a limit.
fn cgroup_room() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/cgroup").ok()?;
    let root = Path::new("/sys/fs/cgroup");
    let mut rooms = Vec::new();
    for line in text.lines() {
        let mut parts = line.splitn(3, ':');
        let (_, controllers, path) = (parts.next()?, parts.next()?, parts.next()?);
        let relative = path.trim_start_matches('/');
        if controllers.is_empty() {
            // cgroup v2: the limit of each folder from this one up to the root.
            let mut dir = root.join(relative);
            loop {
                rooms.extend(room_in(&dir, "memory.max", "memory.current"));
                if dir == root || !dir.pop() {
                    break;
                }
            }
        } else if controllers.split(',').any(|c| c == "memory") {
            // cgroup v1: the process's folder, or the namespace's root if it has none.
            let base = root.join("memory");
            let own = base.join(relative);
            let dir = if own.is_dir() { own } else { base };
            rooms.extend(room_in(&dir, "memory.limit_in_bytes", "memory.usage_in_bytes"));
        }
    }
    rooms.into_iter().min()
}

/// `limit - usage` read from two files of `dir`; `None` if unlimited ("max", or a number
/// of 2^62 and above, as cgroup v1 writes "no limit") or unreadable.
fn room_in(dir: &Path, limit: &str, usage: &str) -> Option<u64> {
    let read = |name: &str| std::fs::read_to_string(dir.join(name)).ok();
    let limit: u64 = read(limit)?.trim().parse().ok()?;
    if limit >= 1 << 62 {
        return None;
    }
    let usage: u64 = read(usage).and_then(|u| u.trim().parse().ok()).unwrap_or(0);
    Some(limit.saturating_sub(usage))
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
