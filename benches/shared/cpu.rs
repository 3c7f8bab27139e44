//! CPU time beside wall time, for the benches that report both: the one reader of it, which
//! the benches include by `#[path]`.

use std::time::{Duration, Instant};

/// The process's CPU time so far, user and system (`getrusage`).
pub fn cpu_time() -> Duration {
    // SAFETY: getrusage only writes the struct it is given, which is zeroed and ours.
    let mut u: libc::rusage = unsafe { std::mem::zeroed() };
    let ok = unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut u) } == 0;
    assert!(ok, "getrusage");
    let tv = |t: libc::timeval| Duration::new(t.tv_sec as u64, t.tv_usec as u32 * 1000);
    tv(u.ru_utime) + tv(u.ru_stime)
}

/// The wall and CPU time of one call of `f`.
pub fn time<T>(f: impl FnOnce() -> T) -> (Duration, Duration) {
    let (wall, cpu) = (Instant::now(), cpu_time());
    divan::black_box(f());
    (wall.elapsed(), cpu_time() - cpu)
}
