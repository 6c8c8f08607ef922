//! The process's allocator: the system's, with large blocks marked for
//! transparent huge pages.
//!
//! A big mesh lives in a few large arrays (positions, indices, adjacency,
//! the file's bytes), and the kernel fills each on first touch, one 4 KiB
//! page per fault. On a virtual machine a fault costs microseconds, so a
//! 2.2M-vertex job that touches 600 MB paid about a second in faults
//! alone. Linux's default transparent-huge-page mode is `madvise`: a range
//! the process marks with `MADV_HUGEPAGE` is filled 2 MiB at a time, 512
//! times fewer faults for the same bytes. Where the mode is `never` (or
//! the kernel refuses), the call fails and nothing changes. Small blocks
//! are left alone: they share pages with their neighbours and would only
//! waste memory.

use std::alloc::{GlobalAlloc, Layout, System};

/// Blocks of at least this many bytes are marked (the mark applies only
/// to the 2 MiB-aligned pages inside a block, so smaller ones gain
/// nothing).
const THRESHOLD: usize = 4 << 20;
/// The size of a transparent huge page on x86-64 and most aarch64 kernels.
const HUGE_PAGE: usize = 2 << 20;

/// [`System`] with `madvise(MADV_HUGEPAGE)` on large blocks.
pub struct HugePageAllocator;

/// Marks the whole huge pages of `[ptr, ptr + size)` (the call is advice:
/// its failure is ignored, the memory stays as good as before).
#[cfg(target_os = "linux")]
fn advise(ptr: *mut u8, size: usize) {
    if ptr.is_null() || size < THRESHOLD {
        return;
    }
    let start = (ptr as usize).next_multiple_of(HUGE_PAGE);
    let end = (ptr as usize + size) & !(HUGE_PAGE - 1);
    if end > start {
        // SAFETY: the range lies inside a block the allocator just handed
        // out; MADV_HUGEPAGE changes how it is backed, never its contents.
        unsafe {
            libc::madvise(start as *mut libc::c_void, end - start, libc::MADV_HUGEPAGE);
        }
    }
}

#[cfg(not(target_os = "linux"))]
fn advise(_ptr: *mut u8, _size: usize) {}

// SAFETY: every call is forwarded to `System` unchanged; `advise` only adds
// a hint on memory the caller now owns.
unsafe impl GlobalAlloc for HugePageAllocator {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's layout.
        let ptr = unsafe { System.alloc(layout) };
        advise(ptr, layout.size());
        ptr
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        // SAFETY: forwarded with the caller's layout.
        let ptr = unsafe { System.alloc_zeroed(layout) };
        advise(ptr, layout.size());
        ptr
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: forwarded with the caller's pointer and layout.
        unsafe { System.dealloc(ptr, layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        // SAFETY: forwarded with the caller's pointer, layout and size.
        let new = unsafe { System.realloc(ptr, layout, new_size) };
        if new_size > layout.size() {
            advise(new, new_size);
        }
        new
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn large_blocks_keep_their_contents_through_growth_and_zeroing() {
        let a = HugePageAllocator;
        let size = 3 * THRESHOLD + 12_345;
        let layout = Layout::from_size_align(size, 64).unwrap();
        // SAFETY: the layout is non-zero; every pointer is used within its
        // block and freed with the layout it now has.
        unsafe {
            let zeroed = a.alloc_zeroed(layout);
            assert!(!zeroed.is_null());
            assert!(std::slice::from_raw_parts(zeroed, size)
                .iter()
                .all(|&b| b == 0));
            a.dealloc(zeroed, layout);

            let p = a.alloc(layout);
            assert!(!p.is_null());
            for k in 0..size {
                *p.add(k) = (k % 251) as u8;
            }
            let grown = a.realloc(p, layout, 2 * size);
            assert!(!grown.is_null());
            assert!((0..size).all(|k| *grown.add(k) == (k % 251) as u8));
            a.dealloc(grown, Layout::from_size_align(2 * size, 64).unwrap());
        }
    }
}
