//! `install!` really installs the counter: without it every no-allocation
//! test would pass by counting nothing.

ndo_alloc_count::install!();

#[test]
fn the_installed_counter_sees_allocations() {
    let n = ndo_alloc_count::allocations_of(|| drop(std::hint::black_box(vec![1u8; 8])));
    assert_eq!(n, 1);
    let (len, n) = ndo_alloc_count::allocations_in(|| std::hint::black_box(1u64 + 1));
    assert_eq!((len, n), (2, 0));
}
