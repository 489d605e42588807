//! A global allocator that backs large blocks with transparent huge pages.
//!
//! The EDMD engine's state for the 60,000-grain layer is about 13 MB by its
//! record sizes, read at random places, one event after another: over 3,000
//! pages of 4 KiB, or 7 of 2 MiB. [`HugePages`] hands out every block of at least
//! [`LARGE`] bytes aligned to, and rounded up to, 2 MiB, and marks it with
//! `madvise(MADV_HUGEPAGE)` before anything is written to it, so that Linux
//! maps it with 2 MiB pages where the system allows them
//! (`/sys/kernel/mm/transparent_hugepage/enabled` set to `madvise` or
//! `always`). Where it does not, or on other systems, the advice is ignored
//! and nothing else changes. Smaller blocks go straight to the system
//! allocator.
//!
//! The `shaken` binary and the benches install it with `#[global_allocator]`;
//! the library itself never depends on it (results are the same either way).
//! With it, the Bizon layer of 60,000 ran 1.038 times as fast (collisions per
//! CPU second, builds run one after the other on one core, eight pairs; see
//! the engine docs), and `shaken edmd bench` peaks at 75–81 MB instead of
//! 33 MB: every block from [`LARGE`] up is rounded to whole huge pages, which
//! the kernel backs in full. From 1 MiB up only, the gain was gone (1.000).

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks at least this large get huge pages.
pub const LARGE: usize = 1 << 18;

/// The huge page size on x86-64 and most aarch64 kernels.
const HUGE: usize = 2 << 20;

/// The system allocator, with huge pages for blocks of [`LARGE`] bytes or more.
#[derive(Clone, Copy, Debug, Default)]
pub struct HugePages;

/// The layout a large block is really allocated with: aligned to, and a
/// whole number of, huge pages. A function of the requested layout alone, so
/// that `dealloc` finds the same one.
fn widened(layout: Layout) -> Option<Layout> {
    if layout.size() < LARGE {
        return None;
    }
    let size = layout.size().checked_next_multiple_of(HUGE)?;
    Layout::from_size_align(size, layout.align().max(HUGE)).ok()
}

fn advise(p: *mut u8, size: usize) {
    #[cfg(target_os = "linux")]
    if !p.is_null() {
        // SAFETY: `p` starts a block of `size` bytes just allocated, aligned
        // to 2 MiB; the advice changes how it is backed, never its contents.
        unsafe {
            libc::madvise(p.cast(), size, libc::MADV_HUGEPAGE);
        }
    }
    #[cfg(not(target_os = "linux"))]
    let _ = (p, size);
}

/// A block from the system's `alloc` or `alloc_zeroed` (`from`): widened and
/// advised if large.
///
/// # Safety
/// As for [`GlobalAlloc::alloc`]: `layout` has a non-zero size.
unsafe fn allocate(layout: Layout, from: unsafe fn(&System, Layout) -> *mut u8) -> *mut u8 {
    match widened(layout) {
        Some(wide) => {
            // SAFETY: `wide` is at least as large as `layout`, so non-zero.
            let p = unsafe { from(&System, wide) };
            advise(p, wide.size());
            p
        }
        // SAFETY: the caller's guarantee.
        None => unsafe { from(&System, layout) },
    }
}

// SAFETY: every block comes from `System` and goes back to it with the layout
// it was allocated with (`widened` is a function of the caller's layout,
// which the caller passes unchanged to `dealloc`).
unsafe impl GlobalAlloc for HugePages {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's guarantees.
        unsafe { allocate(layout, <System as GlobalAlloc>::alloc) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: as in `alloc`; fresh mappings are zero and untouched, so the
        // advice still applies to every page.
        unsafe { allocate(layout, <System as GlobalAlloc>::alloc_zeroed) }
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        // SAFETY: `p` was allocated by `alloc` with this `layout`, hence by
        // `System` with `widened(layout)` or `layout` itself.
        unsafe { System.dealloc(p, widened(layout).unwrap_or(layout)) }
    }

    unsafe fn realloc(&self, p: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        let new = Layout::from_size_align(new_size, layout.align());
        match new {
            // Small to small: the system's own realloc, which can grow in place.
            Ok(new) if widened(layout).is_none() && widened(new).is_none() => {
                // SAFETY: forwarded with the caller's guarantees.
                unsafe { System.realloc(p, layout, new_size) }
            }
            // Otherwise a fresh block, the contents copied, the old one freed.
            Ok(new) => unsafe {
                // SAFETY: `new` has a non-zero size (the caller's guarantee);
                // both blocks are valid for the smaller of the two sizes.
                let q = self.alloc(new);
                if !q.is_null() {
                    std::ptr::copy_nonoverlapping(p, q, layout.size().min(new_size));
                    self.dealloc(p, layout);
                }
                q
            },
            Err(_) => std::ptr::null_mut(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_blocks_are_huge_aligned_and_keep_their_contents() {
        let a = HugePages;
        let small = Layout::from_size_align(4096, 8).unwrap();
        let large = Layout::from_size_align(LARGE + 24, 8).unwrap();
        // SAFETY: non-zero layouts; every block is freed with its own layout.
        unsafe {
            let p = a.alloc(small);
            assert!(!p.is_null());
            for k in 0..4096 {
                *p.add(k) = (k % 251) as u8;
            }
            // Small to large: moves to a huge-aligned block, contents kept.
            let q = a.realloc(p, small, large.size());
            assert!(!q.is_null());
            assert_eq!(q as usize % HUGE, 0);
            for k in 0..4096 {
                assert_eq!(*q.add(k), (k % 251) as u8);
            }
            *q.add(large.size() - 1) = 7;
            // Large to small: back to an ordinary block.
            let r = a.realloc(q, large, 100);
            assert!(!r.is_null());
            assert_eq!(*r.add(99), 99);
            a.dealloc(r, Layout::from_size_align(100, 8).unwrap());
            let z = a.alloc_zeroed(large);
            assert_eq!(z as usize % HUGE, 0);
            assert!((0..large.size()).step_by(4093).all(|k| *z.add(k) == 0));
            a.dealloc(z, large);
        }
        assert_eq!(widened(small), None);
        assert_eq!(widened(large).unwrap().size(), HUGE);
        assert_eq!(widened(large).unwrap().align(), HUGE);
    }
}
