//! FreeInstance leaks nothing: the process heap (glibc `mallinfo2`, bytes in use) stays flat
//! over thousands of instantiate → initialize → step → get/serialize/deserialize FMU states →
//! FreeInstance cycles of every FMU, through the C ABI of the built FMUs, in FMI 2.0 and in
//! FMI 3.0. A separate test binary from the fuzzers, so that no other test allocates while
//! the heap is measured.
#![cfg(target_os = "linux")]

#[path = "fmi_fuzz/abi.rs"]
mod abi;
#[path = "fmi3_fuzz/abi.rs"]
mod abi3;
#[path = "fmi_fuzz/var.rs"]
mod var;

use abi::{c_string, heap_in_use, rss_bytes, Env, Loaded};
use std::ffi::{c_char, c_int, c_void};
use std::ptr;
use std::sync::Mutex;

/// The heap is process-wide: the tests of this binary measure one at a time.
static MEASURE: Mutex<()> = Mutex::new(());

const WARM_UP: usize = 200;
const CYCLES: usize = 3000;
/// Average heap growth per cycle tolerated (allocator bookkeeping, lazily grown buffers).
const MAX_GROWTH_PER_CYCLE: f64 = 16.0;

const FMUS: [&str; 6] = [
    "DrivenTerraWheel",
    "Rover",
    "TerraWheel",
    "TerrainEstimator",
    "TractionController",
    "Trivial",
];

fn ok(status: i32, what: &str) {
    assert!(status <= 1, "{what} returned {status}");
}

type I = *mut c_void;

/// The FMU-state functions, which FMI 2.0 and FMI 3.0 give the same C shapes.
struct StateFunctions {
    get: unsafe extern "C" fn(I, *mut I) -> c_int,
    free: unsafe extern "C" fn(I, *mut I) -> c_int,
    size: unsafe extern "C" fn(I, I, *mut usize) -> c_int,
    serialize: unsafe extern "C" fn(I, I, *mut c_char, usize) -> c_int,
    deserialize: unsafe extern "C" fn(I, *const c_char, usize, *mut I) -> c_int,
}

/// Two states got, one serialized and deserialized, `step` run, then one freed, and the
/// others too unless `outstanding`.
///
/// # Safety
/// `c` is a live instance in which every call here is legal.
unsafe fn with_states(c: I, f: &StateFunctions, outstanding: bool, step: impl FnOnce()) {
    let mut a: I = ptr::null_mut();
    let mut b: I = ptr::null_mut();
    ok((f.get)(c, &mut a), "get a");
    ok((f.get)(c, &mut b), "get b");
    let mut size = 0usize;
    ok((f.size)(c, a, &mut size), "size");
    let mut bytes = vec![0u8; size];
    ok(
        (f.serialize)(c, a, bytes.as_mut_ptr().cast(), size),
        "serialize",
    );
    let mut d: I = ptr::null_mut();
    ok(
        (f.deserialize)(c, bytes.as_ptr().cast(), size, &mut d),
        "deserialize",
    );
    step();
    ok((f.free)(c, &mut b), "free b");
    if !outstanding {
        ok((f.free)(c, &mut a), "free a");
        ok((f.free)(c, &mut d), "free d");
    }
}

/// One instance life. `outstanding`: FMU states still held by the master when it frees the
/// instance (the standard makes them the instance's: fmi2FreeInstance frees them).
fn cycle(fmu: &Loaded, outstanding: bool) {
    let env = Env::new(true);
    let name = c_string("leak-check");
    let guid = c_string(&fmu.guid);
    let res = c_string(&fmu.resource_uri);
    let api = &fmu.api;
    // SAFETY: valid strings and callbacks that outlive the instance; every call below is
    // legal in the state it is made in.
    unsafe {
        let c = (fmu.instantiate)(
            name.as_ptr(),
            1,
            guid.as_ptr(),
            res.as_ptr(),
            &*env.callbacks,
            0,
            0,
        );
        assert!(!c.is_null(), "{}: fmi2Instantiate failed", fmu.id);
        ok((api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0), "setup");
        ok((api.enter_initialization_mode)(c), "enter");
        ok((api.exit_initialization_mode)(c), "exit");
        ok((api.do_step)(c, 0.0, 0.01, 1), "doStep");
        let functions = StateFunctions {
            get: api.get_fmu_state.expect("fmi2GetFMUstate"),
            free: api.free_fmu_state.expect("fmi2FreeFMUstate"),
            size: api.serialized_fmu_state_size.expect("size"),
            serialize: api.serialize_fmu_state.expect("serialize"),
            deserialize: api.de_serialize_fmu_state.expect("deserialize"),
        };
        with_states(c, &functions, outstanding, || {
            ok((api.do_step)(c, 0.01, 0.01, 0), "doStep")
        });
        (api.free_instance)(c);
    }
    drop(env);
}

/// One FMI 3.0 instance life, as `cycle`.
fn cycle3(fmu: &abi3::Loaded, outstanding: bool) {
    let env = abi3::Env::new("leak-check");
    let name = c_string("leak-check");
    let token = c_string(&fmu.token);
    let res = c_string(&fmu.resource_path);
    let api = &fmu.api;
    // SAFETY: valid strings and an environment that outlives the instance; every call
    // below is legal in the state it is made in.
    unsafe {
        let c = (api.instantiate)(
            name.as_ptr(),
            token.as_ptr(),
            res.as_ptr(),
            0,
            0,
            0,
            0,
            ptr::null(),
            0,
            env.environment(),
            Some(abi3::logger()),
            ptr::null(),
        );
        assert!(
            !c.is_null(),
            "{}: fmi3InstantiateCoSimulation failed",
            fmu.id
        );
        ok(
            (api.enter_initialization_mode)(c, 0, 0.0, 0.0, 0, 0.0),
            "enter",
        );
        ok((api.exit_initialization_mode)(c), "exit");
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        let mut step = |t: f64| {
            let s = (api.do_step)(
                c,
                t,
                0.01,
                1,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            ok(s, "doStep");
        };
        step(0.0);
        let functions = StateFunctions {
            get: api.get_fmu_state.expect("fmi3GetFMUState"),
            free: api.free_fmu_state.expect("fmi3FreeFMUState"),
            size: api.serialized_fmu_state_size.expect("size"),
            serialize: api.serialize_fmu_state.expect("serialize"),
            deserialize: api.de_serialize_fmu_state.expect("deserialize"),
        };
        with_states(c, &functions, outstanding, || step(0.01));
        (api.free_instance)(c);
    }
    drop(env);
}

/// Heap growth per cycle of `one` after a warm-up, and the RSS growth over the cycles (for
/// the message only: RSS moves in pages and is not returned eagerly).
fn growth(mut one: impl FnMut()) -> (f64, isize) {
    for _ in 0..WARM_UP {
        one();
    }
    let (heap0, rss0) = (heap_in_use(), rss_bytes());
    for _ in 0..CYCLES {
        one();
    }
    let (heap1, rss1) = (heap_in_use(), rss_bytes());
    (
        (heap1 as f64 - heap0 as f64) / CYCLES as f64,
        rss1 as isize - rss0 as isize,
    )
}

fn check(version: u8, outstanding: bool) {
    let _one_at_a_time = MEASURE.lock().unwrap_or_else(|e| e.into_inner());
    let mut leaks = Vec::new();
    for id in FMUS {
        let (per_cycle, rss) = if version == 2 {
            let fmu = Loaded::load(id);
            growth(|| cycle(&fmu, outstanding))
        } else {
            let fmu = abi3::Loaded::load(id);
            growth(|| cycle3(&fmu, outstanding))
        };
        eprintln!(
            "fmi_fuzz_leaks: {id} (FMI {version}): heap {per_cycle:+.1} bytes per cycle over {CYCLES} cycles, RSS {:+} KiB",
            rss / 1024
        );
        if per_cycle > MAX_GROWTH_PER_CYCLE {
            leaks.push(format!(
                "{id} (FMI {version}): the heap grows by {per_cycle:.0} bytes per instance ({:.1} MiB over {CYCLES})",
                per_cycle * CYCLES as f64 / (1024.0 * 1024.0)
            ));
        }
    }
    assert!(
        leaks.is_empty(),
        "FreeInstance leaks:\n{}",
        leaks.join("\n")
    );
}

#[test]
fn free_instance_after_freeing_every_fmu_state_leaks_nothing() {
    check(2, false);
}

#[test]
fn free_instance_frees_the_fmu_states_the_master_still_holds() {
    check(2, true);
}

#[test]
fn fmi3_free_instance_after_freeing_every_fmu_state_leaks_nothing() {
    check(3, false);
}

#[test]
fn fmi3_free_instance_frees_the_fmu_states_the_master_still_holds() {
    check(3, true);
}
