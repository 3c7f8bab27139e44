//! The counting global allocator (per thread) and the observer that reads it at every row, for
//! the allocation tests (`alloc.rs`, `alloc_cli.rs`: each its own binary, a global allocator
//! being one per binary).

// Each binary uses a part.
#![allow(dead_code)]

use hexa::exec::{Event, Observer, Record};
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicU64, Ordering};

struct Counting;

thread_local! {
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

/// The allocations of every thread.
static ALL: AtomicU64 = AtomicU64::new(0);

fn counted() {
    ALLOCATIONS.with(|n| n.set(n.get() + 1));
    ALL.fetch_add(1, Ordering::Relaxed);
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc(layout) }
    }
    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        counted();
        unsafe { System.alloc_zeroed(layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        counted();
        unsafe { System.realloc(ptr, layout, new_size) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

/// The allocations of this thread so far.
pub fn allocations() -> u64 {
    ALLOCATIONS.with(|n| n.get())
}

/// The allocations of every thread so far.
pub fn all_allocations() -> u64 {
    ALL.load(Ordering::Relaxed)
}

/// The steps that allocated: the count at each row against the row before. Keeps nothing that
/// grows: the observer itself does not allocate.
#[derive(Default)]
pub struct Count {
    pub rows: u64,
    pub last: Option<u64>,
    /// Steps (after the first row) in which something was allocated.
    pub moved: u64,
    /// The end of the first such step, s.
    pub moved_at_s: Option<f64>,
    pub transitions: u64,
    /// Rows recorded while sliding, and those of them whose step allocated though no slide
    /// started or ended in it.
    pub sliding_rows: u64,
    pub sliding_moved: u64,
    pub sliding_moved_at_s: Option<f64>,
    /// A slide started or ended since the last row.
    pub slide_event: bool,
}

impl<S> Observer<S> for Count {
    fn record(&mut self, r: &Record<'_, S>) {
        let n = allocations();
        self.rows += 1;
        let moved = self.last.is_some_and(|last| n != last);
        if moved {
            self.moved += 1;
            self.moved_at_s.get_or_insert(r.t_s);
        }
        if r.sliding.is_some() {
            self.sliding_rows += 1;
            if moved && !self.slide_event {
                self.sliding_moved += 1;
                self.sliding_moved_at_s.get_or_insert(r.t_s);
            }
        }
        self.slide_event = false;
        self.last = Some(n);
    }
    fn event(&mut self, e: &Event) {
        match e {
            Event::Transition(_) => self.transitions += 1,
            Event::SlideStart { .. } | Event::SlideEnd(_) => self.slide_event = true,
            _ => {}
        }
    }
}

pub fn read(rel: &str) -> String {
    std::fs::read_to_string(format!(
        "{}/{rel}",
        concat!(env!("CARGO_MANIFEST_DIR"), "/../..")
    ))
    .unwrap()
}

/// The automaton at `rel` configured on the embedded simulation I, as `hexa run FILE` does.
pub fn on_embedded_sim1(rel: &str) -> hexa::config::Config {
    let src = read(rel);
    hexa::config::Config::resolve(&hexa::config::Request {
        automaton: &src,
        default_world: true,
        ..hexa::config::Request::default()
    })
    .unwrap()
}
