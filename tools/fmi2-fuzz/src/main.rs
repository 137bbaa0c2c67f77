//! The project's FMI conformance fuzzer, for FMI 2.0 and FMI 3.0 Co-Simulation. It owns the
//! random call sequences, the shadow state machines of the standards they are checked
//! against, and the process isolation.
//!
//! A sequence is a list of operations generated from a seed: valid and invalid arguments,
//! calls in random orders, FMU states that are saved, restored, serialised and corrupted,
//! freed and made-up handles (FMI 3 also: intermediate-update callbacks that set inputs and
//! try forbidden calls, the Model Exchange / event / clock functions the FMUs refuse). Each
//! call's status is compared with what the standard (the version's state table, argument
//! rules, the README's communication-point rule) expects. Batches run in child processes, so
//! a crash or a hang is counted, not fatal; a failing sequence is shrunk by dropping
//! operations while it still fails (each try in a child), and the smallest is printed.
//!
//! This file is the driver both versions share (random numbers, status check, library
//! loading, the batch / replay / run / shrink commands and their child processes);
//! `runner.rs` the sequence runner, with the operations and shadow state machine both have;
//! `fmi2.rs` and `fmi3.rs` each version's calls (`runner::Api`), sequence generator and
//! the operations only it has.
//!
//! ```text
//! fmi2-fuzz run [--fmi 2|3] --lib target/release/libema.so --guid {..} --sequences N [--seed S] [--batch B]
//! fmi2-fuzz batch <2|3> <lib> <guid> <first-seed> <count>          (child)
//! fmi2-fuzz replay <2|3> <lib> <guid> <seed> <kept-ops|all>          (child)
//! ```

use std::process::{Command, ExitCode, Stdio};
use std::time::{Duration, Instant};

mod fmi2;
mod fmi3;
mod runner;

use runner::{Api, Runner};

/// splitmix64: small, seedable, reproducible.
pub struct Rng(pub u64);

impl Rng {
    fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }
    pub fn below(&mut self, n: u64) -> u64 {
        self.next() % n
    }
    pub fn pick<T: Copy>(&mut self, xs: &[T]) -> T {
        xs[self.below(xs.len() as u64) as usize]
    }
}

/// The log messages of a sequence: counted, and those of errors checked to carry text.
#[derive(Default)]
pub struct Logs {
    pub count: std::cell::Cell<u64>,
    pub bad: std::cell::Cell<u64>,
}

#[derive(Clone, Copy, PartialEq, Debug)]
pub enum Want {
    Ok,
    Err,
}

/// The status names, the same numbers in FMI 2 and 3 (OK 0, Warning 1, Discard 2, Error 3, Fatal 4).
fn status_name(s: i32) -> &'static str {
    ["OK", "Warning", "Discard", "Error", "Fatal"].get(s as usize).copied().unwrap_or("(no status)")
}

/// One checked call: an OK where the standard expects OK, an Error (or Discard) where it
/// expects a refusal.
pub fn check(calls: &mut u64, what: &str, got: i32, want: Want) -> Result<(), String> {
    *calls += 1;
    let ok = got == 0;
    match (want, ok) {
        (Want::Ok, true) | (Want::Err, false) => {
            if !ok && got != 3 && got != 2 {
                return Err(format!("{what}: status {}, expected Error", status_name(got)));
            }
            Ok(())
        }
        _ => Err(format!("{what}: status {} but the standard expects {want:?}", status_name(got))),
    }
}

/// A table of library functions, loaded by name (`fns!`).
pub trait Load: Sized {
    /// # Safety
    /// `lib` exports the functions with the standard's signatures.
    unsafe fn load(lib: &libloading::Library) -> Result<Self, String>;
}

/// Declares a version's function table: each field a function of the standard's headers.
#[macro_export]
macro_rules! fns {
    ($($name:ident: $ty:ty;)*) => {
        #[allow(non_snake_case)]
        pub struct Fns { $($name: $ty,)* }
        impl $crate::Load for Fns {
            unsafe fn load(lib: &libloading::Library) -> Result<Fns, String> {
                // SAFETY: the types are the standard's function types.
                unsafe {
                    Ok(Fns {
                        $($name: *lib.get::<$ty>(stringify!($name).as_bytes()).map_err(|e| e.to_string())?,)*
                    })
                }
            }
        }
    };
}

/// A sequence's operations as printed.
fn ops<V: Api>(seed: u64) -> Vec<String> {
    V::generate(seed).iter().map(|o| format!("{o:?}")).collect()
}

/// Runs a sequence (the ops at `keep`, or all); Err names the failing op.
fn run_sequence<V: Api>(f: &V, guid: &str, seed: u64, keep: Option<&[usize]>) -> (Result<(), String>, u64, u64) {
    let ops = V::generate(seed);
    let mut r = Runner::new(f, guid);
    let idx: Vec<usize> = keep.map_or_else(|| (0..ops.len()).collect(), |k| k.to_vec());
    let mut result = Ok(());
    for &i in &idx {
        if let Err(e) = r.run(ops[i]) {
            result = Err(format!("op {i} {:?}: {e}", ops[i]));
            break;
        }
    }
    r.free_all();
    if result.is_ok() && r.logs().bad.get() > 0 {
        result = Err(format!("{} error messages without text", r.logs().bad.get()));
    }
    (result, r.calls(), r.logs().count.get())
}

/// A loaded FMU library and its function table.
struct Lib<F> {
    _lib: libloading::Library,
    f: F,
}

fn load<F: Load>(lib: &str) -> Lib<F> {
    // SAFETY: loading an FMU library runs no initialisers beyond Rust's.
    let l = unsafe { libloading::Library::new(lib) }.unwrap_or_else(|e| panic!("loading {lib}: {e}"));
    // SAFETY: the FMU exports the standard's functions.
    let f = unsafe { F::load(&l) }.unwrap_or_else(|e| panic!("{lib}: {e}"));
    Lib { _lib: l, f }
}

/// A child run: Ok(stdout) or what went wrong with the process.
fn child(args: &[String], timeout: Duration) -> Result<String, String> {
    let mut ch = Command::new(std::env::current_exe().unwrap())
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| e.to_string())?;
    // Read while the child runs: a batch with many failures writes more than a pipe holds,
    // and a child blocked on a full pipe would be counted as a hang.
    let mut stdout = ch.stdout.take().expect("piped stdout");
    let reader = std::thread::spawn(move || {
        let mut bytes = Vec::new();
        std::io::Read::read_to_end(&mut stdout, &mut bytes).map(|_| bytes)
    });
    let t0 = Instant::now();
    loop {
        match ch.try_wait().map_err(|e| e.to_string())? {
            Some(status) => {
                let out = reader.join().map_err(|_| "reading the child's output panicked")?;
                let text = String::from_utf8_lossy(&out.map_err(|e| e.to_string())?).into_owned();
                return if status.success() { Ok(text) } else { Err(format!("crash ({status})")) };
            }
            None if t0.elapsed() > timeout => {
                let _ = ch.kill();
                let _ = ch.wait();
                return Err(format!("hang (> {timeout:?})"));
            }
            None => std::thread::sleep(Duration::from_millis(2)),
        }
    }
}

/// Shrinks a failing sequence: drops operations one at a time while it still fails (in a
/// child process, so crashes and hangs shrink too).
fn shrink<V: Api>(lib: &str, guid: &str, seed: u64, timeout: Duration) -> (Vec<usize>, String) {
    let ops = ops::<V>(seed);
    let fails = |keep: &[usize]| -> Option<String> {
        let k = keep.iter().map(|i| i.to_string()).collect::<Vec<_>>().join(",");
        let k = if k.is_empty() { "none".to_string() } else { k };
        match child(&["replay".into(), V::NAME.into(), lib.into(), guid.into(), seed.to_string(), k], timeout) {
            Ok(out) if out.starts_with("FAIL") => Some(out.trim().to_string()),
            Ok(_) => None,
            Err(e) => Some(e),
        }
    };
    let mut keep: Vec<usize> = (0..ops.len()).collect();
    let mut why = fails(&keep).unwrap_or_else(|| "did not fail again".into());
    let mut i = 0;
    while i < keep.len() {
        let mut trial = keep.clone();
        trial.remove(i);
        match fails(&trial) {
            Some(w) => {
                keep = trial;
                why = w;
            }
            None => i += 1,
        }
    }
    (keep, why)
}

fn arg<'a>(args: &'a [String], name: &str) -> Option<&'a str> {
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1)).map(|s| s.as_str())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    // The children get the version as their first argument, `run` as --fmi (default 2).
    let version = match args.first().map(|s| s.as_str()) {
        Some("batch" | "replay") => args.get(1).cloned().unwrap_or_default(),
        _ => arg(&args, "--fmi").unwrap_or("2").to_string(),
    };
    match version.as_str() {
        "2" => command::<fmi2::Fns>(&args),
        "3" => command::<fmi3::Fns>(&args),
        v => {
            eprintln!("fmi2-fuzz: --fmi {v}: expected 2 or 3");
            ExitCode::from(2)
        }
    }
}

fn command<V: Api>(args: &[String]) -> ExitCode {
    match args.first().map(|s| s.as_str()) {
        Some("batch") => {
            let args = &args[1..];
            let (lib, guid) = (&args[1], &args[2]);
            let (first, count): (u64, u64) = (args[3].parse().unwrap(), args[4].parse().unwrap());
            let l = load::<V>(lib);
            let (mut calls, mut msgs) = (0, 0);
            for seed in first..first + count {
                let (r, c, m) = run_sequence(&l.f, guid, seed, None);
                calls += c;
                msgs += m;
                if let Err(e) = r {
                    println!("FAIL {seed} {e}");
                }
            }
            println!("DONE {count} {calls} {msgs}");
            ExitCode::SUCCESS
        }
        Some("replay") => {
            let args = &args[1..];
            let (lib, guid, seed) = (&args[1], &args[2], args[3].parse().unwrap());
            let keep: Option<Vec<usize>> = match args[4].as_str() {
                "all" => None,
                "none" => Some(Vec::new()),
                k => Some(k.split(',').map(|x| x.parse().unwrap()).collect()),
            };
            let l = load::<V>(lib);
            match run_sequence(&l.f, guid, seed, keep.as_deref()).0 {
                Ok(()) => println!("PASS"),
                Err(e) => println!("FAIL {e}"),
            }
            ExitCode::SUCCESS
        }
        Some("run") => {
            let lib = arg(args, "--lib").expect("--lib");
            let guid = arg(args, "--guid").expect("--guid");
            let total: u64 = arg(args, "--sequences").unwrap_or("10000").parse().unwrap();
            let seed0: u64 = arg(args, "--seed").unwrap_or("1").parse().unwrap();
            let batch: u64 = arg(args, "--batch").unwrap_or("2000").parse().unwrap();
            let timeout = Duration::from_secs(arg(args, "--timeout-s").unwrap_or("120").parse().unwrap());
            let t0 = Instant::now();
            let (mut calls, mut msgs, mut crashes, mut hangs) = (0u64, 0u64, 0u64, 0u64);
            let mut failing: Vec<u64> = Vec::new();
            let mut first = seed0;
            while first < seed0 + total {
                let count = batch.min(seed0 + total - first);
                let a =
                    vec!["batch".into(), V::NAME.into(), lib.into(), guid.into(), first.to_string(), count.to_string()];
                match child(&a, timeout) {
                    Ok(out) => {
                        for line in out.lines() {
                            let w: Vec<&str> = line.splitn(3, ' ').collect();
                            match w[0] {
                                "FAIL" => failing.push(w[1].parse().unwrap()),
                                "DONE" => {
                                    let d: Vec<u64> = line.split(' ').skip(2).map(|x| x.parse().unwrap()).collect();
                                    calls += d[0];
                                    msgs += d[1];
                                }
                                _ => {}
                            }
                        }
                    }
                    Err(e) => {
                        // Find the sequences that crash or hang, one child each.
                        for seed in first..first + count {
                            match child(
                                &[
                                    "replay".into(),
                                    V::NAME.into(),
                                    lib.into(),
                                    guid.into(),
                                    seed.to_string(),
                                    "all".into(),
                                ],
                                Duration::from_secs(10),
                            ) {
                                Ok(out) if out.starts_with("FAIL") => failing.push(seed),
                                Ok(_) => {}
                                Err(e2) => {
                                    if e2.starts_with("hang") {
                                        hangs += 1
                                    } else {
                                        crashes += 1
                                    }
                                    failing.push(seed);
                                }
                            }
                        }
                        eprintln!("batch {first}..{}: {e}", first + count);
                    }
                }
                first += count;
            }
            let secs = t0.elapsed().as_secs_f64();
            println!(
                "fmi2-fuzz (FMI {}) {lib}: {total} sequences, {calls} checked calls, {msgs} log messages, \
                 {} failing sequences ({crashes} crashes, {hangs} hangs), {secs:.1} s",
                V::NAME,
                failing.len()
            );
            if let Some(&seed) = failing.iter().min_by_key(|&&s| V::generate(s).len()) {
                let (keep, why) = shrink::<V>(lib, guid, seed, Duration::from_secs(10));
                let ops = ops::<V>(seed);
                println!("smallest failing sequence (seed {seed}, {} of {} ops): {why}", keep.len(), ops.len());
                for i in keep {
                    println!("  {i}: {}", ops[i]);
                }
                return ExitCode::FAILURE;
            }
            ExitCode::SUCCESS
        }
        _ => {
            eprintln!(
                "usage: fmi2-fuzz run [--fmi 2|3] --lib <path> --guid <guid> [--sequences N] [--seed S] [--batch B] \
                 [--timeout-s T]"
            );
            ExitCode::from(2)
        }
    }
}
