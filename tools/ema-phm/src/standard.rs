//! The standard commands (sine, high-slope ramp, open-loop step, closed-loop step) on both
//! FMUs at nominal (or given) fault levels: CSV of the time responses, SVG figures EMA against
//! monitor, and a summary table (C per signal, fundamental of the motor velocity).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::{Context, Result};
use serde::Serialize;

use crate::analysis::{analyse, RunAnalysis};
use crate::plots::Figure;
use crate::report::figures::spectrum_figure;
use crate::report::html::markdown_to_html;
use crate::scenario::{Scenario, StdCommand};
use crate::signals::{
    short_label, COMMON_OUTPUTS, CURRENT_REFERENCE, MOTOR_TORQUE, MOTOR_VELOCITY, USER_POSITION, USER_VELOCITY,
};
use crate::sweep::{run_pool, Pair};
use crate::trace::Trace;

#[derive(Debug, Clone, Serialize)]
pub struct StandardRow {
    pub command: String,
    pub label: String,
    pub closed_loop: bool,
    pub duration: f64,
    pub analysis: RunAnalysis,
    pub final_user_position_ema: f64,
    pub final_user_position_monitor: f64,
}

/// Run each scenario on both FMUs; returns (scenario, EMA trace, monitor trace, analysis).
pub fn run_pairs(
    pair: &Pair,
    scenarios: &[Scenario],
    faults: &[(String, f64)],
) -> Result<Vec<(Trace, Trace, RunAnalysis)>> {
    for (n, v) in faults {
        pair.ema.check_value(n, *v)?;
    }
    let eo = pair.ema_outputs();
    let mo = pair.monitor_outputs();
    run_pool(pair, scenarios.len(), "standard commands", |w, i| {
        let sc = &scenarios[i];
        let e = w.ema.simulate(sc, faults, &eo)?;
        let m = w.monitor.simulate(sc, &[], &mo)?;
        let a = analyse(sc, faults, &e, &m, pair.motor)?;
        Ok((e, m, a))
    })
}

/// Figures EMA vs monitor of one run.
pub fn time_figures(sc: &Scenario, label: &str, e: &Trace, m: &Trace, dir: &Path) -> Result<Vec<String>> {
    let mut names = Vec::new();
    for sig in [USER_POSITION, USER_VELOCITY, MOTOR_VELOCITY, MOTOR_TORQUE, CURRENT_REFERENCE] {
        let (Some(a), Some(b)) = (e.get(sig), m.get(sig)) else { continue };
        let name = format!("{}_{}.svg", sc.name, sig.replace('.', "_"));
        let mut fig = Figure::new(&format!("{} - {label}", short_label(sig)), "time [s]", sig)
            .line("EMA", &e.time, a, 1)
            .line("monitor", &m.time, b, 0);
        if sig == USER_POSITION {
            let cmd: Vec<f64> = e.time.iter().map(|t| sc.command.at(*t)).collect();
            fig = fig.line("command", &e.time, &cmd, 2);
        }
        fig.render_svg(&dir.join(&name))?;
        names.push(name);
    }
    Ok(names)
}

/// Run the standard commands on both FMUs and write the folder `out`; returns the summary
/// table (text) and its rows.
pub fn run_standard(pair: &Pair, faults: &[(String, f64)], out: &Path) -> Result<(String, Vec<StandardRow>)> {
    std::fs::create_dir_all(out).with_context(|| format!("cannot create {}", out.display()))?;
    let scenarios: Vec<Scenario> = StdCommand::ALL.iter().map(|c| c.scenario()).collect();
    let res = run_pairs(pair, &scenarios, faults)?;
    let mut rows = Vec::new();
    let mut md = String::from("# Standard commands, EMA against monitor\n\n");
    writeln!(
        md,
        "EMA `{}`, monitor `{}`, faults: {}.\n",
        pair.ema.path.display(),
        pair.monitor.path.display(),
        if faults.is_empty() {
            "FMU defaults (nominal)".to_string()
        } else {
            faults.iter().map(|(n, v)| format!("{n} = {v}")).collect::<Vec<_>>().join(", ")
        }
    )?;
    for ((sc, cmd), (e, m, a)) in scenarios.iter().zip(StdCommand::ALL).zip(&res) {
        e.write_csv(&out.join(format!("ema_{}.csv", sc.name)))?;
        m.write_csv(&out.join(format!("monitor_{}.csv", sc.name)))?;
        let mut names = time_figures(sc, &cmd.label(), e, m, out)?;
        for sig in [MOTOR_VELOCITY, USER_VELOCITY] {
            let name = format!("{}_spectrum_{}.svg", sc.name, sig.replace('.', "_"));
            if spectrum_figure(sc, e, m, sig, &cmd.label(), &out.join(&name))? {
                names.push(name);
            }
        }
        writeln!(md, "## {}\n", cmd.label())?;
        for n in names {
            writeln!(md, "![{n}]({n})")?;
        }
        writeln!(md)?;
        let last = |t: &Trace| t.get(USER_POSITION).and_then(|v| v.last().copied()).unwrap_or(f64::NAN);
        rows.push(StandardRow {
            command: sc.name.clone(),
            label: cmd.label(),
            closed_loop: sc.closed_loop,
            duration: sc.duration,
            analysis: a.clone(),
            final_user_position_ema: last(e),
            final_user_position_monitor: last(m),
        });
    }
    let mut table = String::new();
    write!(table, "{:<10}", "command")?;
    for s in COMMON_OUTPUTS {
        write!(table, " {:>17}", format!("C {}", short_label(s)).chars().take(17).collect::<String>())?;
    }
    writeln!(table, " {:>10} {:>12} {:>12}", "f_M [Hz]", "theta_U EMA", "theta_U mon")?;
    for r in &rows {
        write!(table, "{:<10}", r.command)?;
        for s in COMMON_OUTPUTS {
            write!(table, " {:>17.6}", r.analysis.c(s))?;
        }
        let f = r.analysis.motor_lines.as_ref().map(|l| l.fundamental.freq).unwrap_or(f64::NAN);
        writeln!(table, " {:>10.1} {:>12.6} {:>12.6}", f, r.final_user_position_ema, r.final_user_position_monitor)?;
    }
    writeln!(md, "## Summary\n\n```\n{table}```")?;
    std::fs::write(out.join("index.html"), markdown_to_html(&md, "EMA standard commands"))?;
    std::fs::write(out.join("report.md"), md)?;
    std::fs::write(out.join("summary.json"), serde_json::to_string_pretty(&rows)?)?;
    Ok((table, rows))
}
