//! A measured case from recorded signals: C of a recorded EMA signal (CSV) against the
//! monitor run on the same command and grid (the recorded command if the file has one,
//! otherwise the standard command over the recording's duration).

use std::path::Path;

use anyhow::{anyhow, bail, Result};

use crate::campaign::MapParam;
use crate::correlation::correlation;
use crate::fmu_runner::FmuInstance;
use crate::scenario::{interp, Scenario};
use crate::signals::COMMAND;
use crate::sweep::Pair;
use crate::trace::Trace;

/// C of a recorded signal (CSV) against the monitor run on the same command and grid.
pub fn measured_from_csv(pair: &Pair, p: &MapParam, path: &Path) -> Result<f64> {
    let tr = Trace::read_csv(path, &[p.signal.as_str()])?;
    let cmd = Trace::read_csv(path, &[COMMAND]).ok();
    let std = p.command.scenario();
    let dt = tr.dt();
    let t0 = tr.time[0];
    if tr.time.windows(2).any(|w| ((w[1] - w[0]) - dt).abs() > 1e-3 * dt) {
        bail!("{}: the time column is not uniformly sampled", path.display());
    }
    let duration = tr.time[tr.len() - 1] - t0;
    let sc = match cmd {
        Some(c) => {
            let times: Vec<f64> = c.time.iter().map(|t| t - t0).collect();
            Scenario::from_table(&std.name, times, c.get(COMMAND).unwrap().to_vec(), std.closed_loop, dt)
        }
        None => Scenario { duration, dt, ..std },
    };
    let mut mon = FmuInstance::new(pair.monitor.clone())?;
    let m = mon.simulate(&sc, &[], std::slice::from_ref(&p.signal))?;
    let xs: Vec<f64> = tr.time.iter().map(|t| t - t0).collect();
    let x = tr.get(&p.signal).unwrap();
    let x_t: Vec<f64> = m.time.iter().map(|&t| interp(&xs, x, t)).collect();
    correlation(&x_t, m.get(&p.signal).unwrap(), &m.time)
        .map_err(|e| anyhow!("{}: C of {}: {e}", path.display(), p.signal))
}
