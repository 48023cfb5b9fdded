//! Static optimisation and inverse dynamics allocate nothing per frame.
//!
//! A counting global allocator counts every allocation (and reallocation)
//! of this test binary; after a few warm-up frames (which size the buffers
//! the solvers keep), solving many more frames must not allocate at all.
//! Data: OpenSim's gait10dof18musc walk and gait2392 walk1 SO setups
//! (tests/data/so, see tests/data/SOURCES.md), whose frames are all solved
//! by the dual Newton method (a frame Clarabel takes may allocate).

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::PathBuf;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCATIONS: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        ALLOCATIONS.fetch_add(1, Ordering::Relaxed);
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn allocations() -> usize {
    ALLOCATIONS.load(Ordering::Relaxed)
}

fn setup(rel: &str) -> sinew_so::setup::LoadedSo {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let s = sinew_io::so_setup::read(&root.join(rel)).expect("setup");
    sinew_pipeline::tools::load_so_setup(&s, false, false).expect("load")
}

const WARM_UP: usize = 3;

/// Frames after the warm-up that are solved with the allocation count held.
fn check(rel: &str) {
    let so = setup(rel);
    // The preparation on this thread: a large table would otherwise be
    // prepared on rayon's pool, whose workers may still be starting (and
    // allocating) while the frames are counted.
    let prep = sinew_id::preprocess::PrepOptions { threads: Some(1), ..so.options.prep.clone() };
    let traj = sinew_id::preprocess::prepare(&so.model, &so.coordinates, &prep).expect("prepare");
    let n_frames = traj.times_s.len();
    assert!(n_frames > WARM_UP + 50, "{rel}: {n_frames} frames");

    // Static optimisation, one worker's frames.
    let mut solver = sinew_so::tool::FrameSolver::new(&so.model, &so.model, &traj, so.loads.as_ref(), &so.options).expect("set-up");
    let mut row = solver.new_frame();
    for f in 0..WARM_UP {
        solver.solve_frame(f, &mut row).expect("frame");
    }
    let before = allocations();
    let mut iterations = 0;
    for f in WARM_UP..n_frames {
        solver.solve_frame(f, &mut row).expect("frame");
        assert!(row.diagnostics.unmet.is_empty() && row.diagnostics.failed.is_none(), "{rel}: frame {f} not met");
        iterations += row.diagnostics.iterations;
    }
    let during = allocations() - before;
    assert_eq!(during, 0, "{rel}: {during} allocations over {} SO frames", n_frames - WARM_UP);
    assert!(iterations > 0);
    // The frames were really solved: activations within their bounds and
    // the demand met.
    assert!(row.activations.iter().any(|a| *a > 1e-3), "{rel}: {:?}", row.activations);

    // Inverse dynamics, one worker's frames.
    // As OpenSim's ID setups of these trials: muscles excluded.
    let opts = sinew_id::tool::IdOptions { forces_to_exclude: vec!["Muscles".into()], ..Default::default() };
    let mut id = sinew_id::tool::IdFrames::new(&so.model, &traj, so.loads.as_ref(), &opts).expect("set-up");
    let mut tau = vec![0.0; so.model.nq()];
    let mut body_forces = vec![0.0; id.n_body_force_columns()];
    for f in 0..WARM_UP {
        id.solve_frame(f, &mut tau, &mut body_forces).expect("frame");
    }
    let before = allocations();
    for f in WARM_UP..n_frames {
        id.solve_frame(f, &mut tau, &mut body_forces).expect("frame");
    }
    let during = allocations() - before;
    assert_eq!(during, 0, "{rel}: {during} allocations over {} ID frames", n_frames - WARM_UP);
    assert!(tau.iter().all(|t| t.is_finite()) && tau.iter().any(|t| t.abs() > 1.0), "{rel}: {tau:?}");
}

#[test]
fn so_and_id_frames_allocate_nothing() {
    // The counter counts.
    let before = allocations();
    std::hint::black_box(vec![1u8; 16]);
    assert!(allocations() > before);
    // One test: the counter is global to the binary.
    check("tests/data/so/gait10dof18musc/setup_SO.xml");
    check("tests/data/so/gait2392/setup_SO.xml");
}
