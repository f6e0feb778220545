//! What a second thread can give on this machine, whatever the code: the speed-up of two
//! threads over one on loops of known character, to read the kernel's own second-thread
//! ratios against (benches/README.md, issue 14).
//!
//!     cargo bench -p dem-core --bench two_threads
//!
//! - `latency`: a chain of dependent square roots, each thread its own: the processor waits
//!   on every result, so two threads gain twice over on two cores and on the two hardware
//!   threads of one core alike;
//! - `throughput`: 32 independent multiply-adds per iteration, enough to keep a core's
//!   floating-point units busy from one thread: two threads gain twice over on two cores,
//!   nothing on the two hardware threads of one core, which share those units;
//! - `cache`: a dependent sum over an array of 1 MiB per thread (resident in the L2 cache).
//!
//! Each is timed seven times on one thread doing both halves and on two threads a half each;
//! the best and the worst time of each are printed with the ratio of the best. On this
//! project's machine (two virtual processors of a shared host) a `throughput` loop ran in
//! either of two times a factor two apart, from run to run: the host sometimes runs other
//! work on the hardware thread that shares the core, which halves what a thread of
//! floating-point-bound code gets. The worst times show that mode; the best, the machine
//! alone.

use std::hint::black_box;
use std::time::Instant;

fn latency(n: usize, seed: f64) -> f64 {
    let mut x = seed;
    for _ in 0..n {
        x = (x * 1.000_000_1 + 1e-9).sqrt() + 0.5;
    }
    x
}

fn throughput(n: usize, seed: f64) -> f64 {
    let mut x = [0.0; 32];
    for (k, v) in x.iter_mut().enumerate() {
        *v = seed + k as f64;
    }
    for _ in 0..n {
        for v in x.iter_mut() {
            *v = *v * 0.999_999 + 1e-7;
        }
    }
    x.iter().sum()
}

fn cache(values: &mut [f64], passes: usize) -> f64 {
    let mut sum = 0.0;
    for _ in 0..passes {
        for x in values.iter_mut() {
            *x += 1.0;
            sum += *x;
        }
    }
    sum
}

/// One half of a loop's work, by index (0 or 1).
type Work<'a> = dyn Fn(usize) -> f64 + Sync + 'a;

/// Best and worst of seven timings of `work(half)` for both halves, on one thread and on two.
fn timings(pool: &rayon::ThreadPool, work: &Work<'_>) -> [(f64, f64); 2] {
    let time = |f: &dyn Fn() -> f64| {
        (0..7).fold((f64::INFINITY, 0.0f64), |(best, worst), _| {
            let start = Instant::now();
            black_box(f());
            let seconds = start.elapsed().as_secs_f64();
            (best.min(seconds), worst.max(seconds))
        })
    };
    let one = time(&|| work(0) + work(1));
    let two = time(&|| {
        let (a, b) = pool.join(|| work(0), || work(1));
        a + b
    });
    [one, two]
}

fn main() {
    let pool = rayon::ThreadPoolBuilder::new().num_threads(2).build().expect("a pool of two threads");
    let halves: Vec<std::sync::Mutex<Vec<f64>>> = (0..2).map(|_| std::sync::Mutex::new(vec![0.0; 1 << 17])).collect();
    let loops: [(&str, Box<Work<'_>>); 3] = [
        ("latency", Box::new(|half| latency(20_000_000, half as f64))),
        ("throughput", Box::new(|half| throughput(20_000_000, half as f64))),
        ("cache", Box::new(|half| cache(&mut halves[half].lock().unwrap(), 200))),
    ];
    println!("| loop | one thread, best-worst s | two threads, best-worst s | speed-up of the best |\n|---|---|---|---|");
    for (name, work) in &loops {
        let [one, two] = timings(&pool, work.as_ref());
        println!("| {name} | {:.4}-{:.4} | {:.4}-{:.4} | {:.2} |", one.0, one.1, two.0, two.1, one.0 / two.0);
    }
}
