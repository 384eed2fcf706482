//! The SPD path of MassSolver::solve allocates nothing (checked with a counting allocator;
//! this binary holds a single test so no other test allocates meanwhile).

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

use ergon_solve::MassSolver;

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::SeqCst);
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn spd_solves_do_not_allocate() {
    let n = 4;
    // Tridiagonal SPD: 4 on the diagonal, 1 beside it.
    let mut m = Vec::new();
    for i in 0..n {
        for j in i..n {
            m.push(match j - i {
                0 => 4.0,
                1 => 1.0,
                _ => 0.0,
            });
        }
    }
    let mut solver = MassSolver::new(n);
    let mut f = vec![1.0; n];
    solver.solve(&m, &mut f).unwrap();
    let before = ALLOCS.load(Ordering::SeqCst);
    for _ in 0..10 {
        f.iter_mut().for_each(|v| *v = 1.0);
        solver.solve(&m, &mut f).unwrap();
    }
    assert_eq!(ALLOCS.load(Ordering::SeqCst), before);
    // Row 0: 4 x0 + x1 = 1 with the symmetric solution x0 = x3, x1 = x2.
    assert!((4.0 * f[0] + f[1] - 1.0).abs() < 1e-14);
    assert!((f[0] + 4.0 * f[1] + f[2] - 1.0).abs() < 1e-14);
}
