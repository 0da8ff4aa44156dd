//! A cache hint for the searches: ask for an element's cache line before it
//! is read, so that the miss overlaps other work instead of stalling it.
//! The fresh search reads each expanded cell's 8 edge records once, from
//! an array larger than the cache; naming the line when the cell is queued
//! makes that read a hit by the time the cell is expanded.

/// Starts loading the cache line of `slice[index]`; nothing when `index`
/// is out of range or the target has no prefetch instruction. It changes
/// no value: a prefetch reads nothing into the program.
#[inline(always)]
pub(super) fn prefetch<T>(slice: &[T], index: usize) {
    #[cfg(target_arch = "x86_64")]
    if let Some(item) = slice.get(index) {
        let line = std::ptr::from_ref(item).cast::<i8>();
        #[expect(
            unsafe_code,
            reason = "_mm_prefetch only names a line of a live slice element; it reads no memory into the program and cannot fault"
        )]
        // SAFETY: `line` points into `slice`, which outlives the call;
        // PREFETCHT0 has no architectural effect beyond the cache.
        unsafe {
            std::arch::x86_64::_mm_prefetch::<{ std::arch::x86_64::_MM_HINT_T0 }>(line);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (slice, index);
}
