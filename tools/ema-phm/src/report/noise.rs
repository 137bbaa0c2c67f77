//! The report's sections on what the numbers are read from and how well: the windows (what
//! each holds, measured on the nominal runs), the line amplitudes' error (bins against peaks),
//! and the noise (the model's numerical noise that sets the trend threshold, and what
//! realistic sensor noise does to C, the trends, the maps and the identification).

use std::fmt::Write as _;
use std::path::Path;

use anyhow::Result;

use crate::format::f3;
use crate::precursors::{NoiseFloor, Quantity, NOISE_SIGMAS};
use crate::results::StudyResults;
use crate::scenario::{Scenario, StdCommand};
use crate::signals::{short_label, COMMON_OUTPUTS, MOTOR_VELOCITY, USER_POSITION};
use crate::spectrum::{amplitude_spectrum, LineId, LINE_NAMES};

/// The nominal ramp: when the motor speed settles (the last sample outside 1 % of its mean
/// over the spectrum window, plus one step) and how close the surface comes to its stop.
fn ramp_window_figures(r: &StudyResults, sc: &Scenario) -> Option<(f64, f64, f64)> {
    let (_, _, tr) = r.traces.iter().find(|(l, _, _)| l == "nominal ramp")?;
    let w = tr.get(MOTOR_VELOCITY)?;
    let i0 = sc.steady_index().min(w.len());
    let mean = w[i0..].iter().sum::<f64>() / (w.len() - i0).max(1) as f64;
    let last_out = w.iter().rposition(|v| (v - mean).abs() > 0.01 * mean.abs())?;
    let settled = tr.time[(last_out + 1).min(tr.len() - 1)];
    let end = *tr.get(USER_POSITION)?.last()?;
    let stop = ema_physics::Params::reference().stop_max;
    Some((settled, end, stop - end))
}

/// The relative error of the bins and of the peak reading on seven lines of known amplitude
/// at the ratios of f0, between bins, over the ramp's window: (largest bin error, largest
/// refined error).
fn synthetic_amplitude_error(sc: &Scenario, f0: f64) -> (f64, f64) {
    let n = sc.steps() - sc.steady_index();
    let x: Vec<f64> = (0..n)
        .map(|k| k as f64 * sc.dt)
        .map(|t| LINE_NAMES.iter().map(|(_, q)| 0.01 * (2.0 * std::f64::consts::PI * f0 * q * t + q).sin()).sum())
        .collect();
    let Some(binned) = amplitude_spectrum(&x, sc.dt).lines(f0) else { return (f64::NAN, f64::NAN) };
    let fine = binned.refined(&x, sc.dt);
    let worst = |l: &crate::spectrum::Lines| l.all().iter().map(|l| (l.amp - 0.01).abs() / 0.01).fold(0.0, f64::max);
    (worst(&binned), worst(&fine))
}

/// The windows and what each holds; the amplitude error of bins against peaks.
pub(super) fn windows_and_lines(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = figs;
    writeln!(md, "## Windows and line amplitudes\n")?;
    writeln!(md, "| command | run | spectrum window | resolution | holds |\n|---|---|---|---|---|")?;
    for (c, sc) in StdCommand::MAP_COMMANDS.iter().zip(scen) {
        writeln!(
            md,
            "| {} | 0-{} s | {}-{} s | {} Hz | {} |",
            c.name(),
            sc.duration,
            sc.steady_from,
            sc.duration,
            f3(1.0 / (sc.duration - sc.steady_from)),
            c.window_contents()
        )?;
    }
    let ri = crate::campaign::cmd_index(StdCommand::Ramp);
    if let Some((settled, end, margin)) = ramp_window_figures(r, &scen[ri]) {
        writeln!(
            md,
            "\nMeasured on the nominal ramp: the motor speed stays within 1 % of its window mean from {} s \
            on, and the window opens at {} s; the surface ends at {} rad, {} rad from its stop.",
            f3(settled),
            scen[ri].steady_from,
            f3(end),
            f3(margin)
        )?;
    }
    // bins against peaks over every ramp run of the single-fault sweeps
    let mut errs: Vec<f64> = Vec::new();
    for s in r.single.iter().filter(|s| s.command == StdCommand::Ramp) {
        if let (Some(b), Some(f)) = (&s.run.motor_lines_binned, &s.run.motor_lines) {
            let reference = f.fundamental.amp;
            for id in LineId::ALL {
                let (lb, lf) = (b.get(id), f.get(id));
                if lf.amp.is_finite() && lf.amp >= 0.01 * reference {
                    errs.push((lf.amp - lb.amp) / lf.amp);
                }
            }
        }
    }
    if !errs.is_empty() {
        errs.sort_by(f64::total_cmp);
        let pct = |p: f64| errs[((p * (errs.len() - 1) as f64).round() as usize).min(errs.len() - 1)];
        let (median, p90, max) = (pct(0.5), pct(0.9), errs[errs.len() - 1]);
        // the Hann window's largest scalloping loss is 1.42 dB (15.1 %): a larger miss is a bin on
        // the flank of a line whose peak lies beyond the located bin
        let flank = errs.iter().filter(|e| **e > 0.151).count();
        let f0 = r
            .trend(crate::faults::FaultKind::Friction, StdCommand::Ramp, Quantity::FundamentalFreq)
            .map_or(2040.0, |t| t.values[0]);
        let (syn_bin, syn_fine) = synthetic_amplitude_error(&scen[ri], f0);
        writeln!(
            md,
            "\nLine amplitudes are read at each line's peak (the Hann-windowed DTFT maximised within one \
            bin of the located bin), not at the bin. Over the {} lines above 1 % of f_M in the ramp runs \
            of the single-fault sweeps, the bins read {:.1} % low (median; 90th percentile {:.1} %, largest \
            {:.1} %; {} beyond the Hann window's 15.1 % scalloping loss, where the located bin lies on \
            the flank of a line whose peak is beyond it). On \
            seven lines of known amplitude at the ratios of the nominal f_M ({} Hz) over the same window, \
            the bins err by up to {:.1} % and the peak reading by {:.1e} (its amplitude error).\n",
            errs.len(),
            100.0 * median,
            100.0 * p90,
            100.0 * max,
            flank,
            f3(f0),
            100.0 * syn_bin,
            syn_fine
        )?;
    }
    Ok(())
}

/// One row per command and C: the numerical noise and, if run, the sensor noise.
fn noise_table(md: &mut String, ideal: &NoiseFloor, noisy: Option<&NoiseFloor>) -> Result<()> {
    writeln!(
        md,
        "| command | C of | numerical 3 sigma | with sensor noise: mean shift | with sensor noise: 3 sigma \
        |\n|---|---|---|---|---|"
    )?;
    for c in StdCommand::MAP_COMMANDS {
        for s in COMMON_OUTPUTS {
            let q = Quantity::C(s);
            let (shift, n3) = match noisy {
                Some(n) => {
                    let m = |f: &NoiseFloor| f.rows.iter().find(|r| r.command == c && r.quantity == q).map(|r| r.mean);
                    let shift = m(n).zip(m(ideal)).map_or(f64::NAN, |(a, b)| a - b);
                    (format!("{shift:+.2e}"), format!("{:.2e}", n.threshold(c, q)))
                }
                None => ("-".into(), "-".into()),
            };
            writeln!(md, "| {} | {} | {:.2e} | {shift} | {n3} |", c.name(), short_label(s), ideal.threshold(c, q))?;
        }
    }
    Ok(())
}

/// The noise floors and what sensor noise does.
pub(super) fn noise_section(md: &mut String, r: &StudyResults, figs: &Path, scen: &[Scenario]) -> Result<()> {
    let _ = (figs, scen);
    writeln!(md, "## Noise\n")?;
    writeln!(
        md,
        "The model's numerical noise: {}. A trend step counts as a change only beyond {NOISE_SIGMAS} \
        sigma of it (the column \"numerical 3 sigma\"; 0 where the reruns agree to the bit). The \
        previous study's fixed 2e-5 for C was below it where the value here is larger.\n",
        r.noise_floor.source
    )?;
    let sn = r.sensor_noise.as_ref();
    noise_table(md, &r.noise_floor, sn.map(|n| &n.floor))?;
    let Some(n) = sn else {
        writeln!(md, "\nThe sensor-noise repetition was not run.\n")?;
        return Ok(());
    };
    writeln!(
        md,
        "\nWith sensor noise (`SensorNoise::REALISTIC`: surface position {:e} rad, an RVDT read by a \
        16-bit converter over the +-0.5 rad stroke, about 1.3 LSB; motor speed {} rad/s, 0.1 % of the \
        ramp's 530 rad/s from a resolver-to-digital converter; phase currents {} A, about 0.5 % of the 20 A \
        full scale rms from Hall-effect transducers; an assumption, since the paper names ADC, noise and \
        offset but gives no levels): {}.\n",
        n.noise.position, n.noise.speed, n.noise.current, n.floor.source
    )?;
    writeln!(
        md,
        "Trends: of the {} C trends of the single-fault sweeps (paper's range), {} change their verdict \
        when a step must exceed 3 sigma of the sensor noise: {}.\n",
        n.c_trends,
        n.trend_changes.len(),
        if n.trend_changes.is_empty() {
            "none".to_string()
        } else {
            n.trend_changes
                .iter()
                .map(|t| {
                    format!(
                        "{} / {} / {} {} -> {}",
                        t.quantity,
                        t.command.name(),
                        t.fault.key(),
                        t.ideal.label(),
                        t.noisy.label()
                    )
                })
                .collect::<Vec<_>>()
                .join("; ")
        }
    )?;
    for (m, ideal) in n.maps.iter().zip(&r.default_maps) {
        writeln!(
            md,
            "- map {} with noise: non-intersecting {}, monotonic in friction {}, usable {}{} (ideal: usable {})",
            m.param.label(),
            m.quality.non_intersecting,
            m.quality.monotonic_g1,
            m.quality.usable,
            if m.quality.reason.is_empty() { String::new() } else { format!(" ({})", m.quality.reason) },
            ideal.quality.usable
        )?;
    }
    let iv = |i: &crate::identify::Interval| match (i.low, i.high) {
        (Some(a), Some(b)) => format!("[{}, {}] (estimate {})", f3(a), f3(b), f3(i.estimate)),
        _ => format!("empty (estimate {})", f3(i.estimate)),
    };
    if let Some(f) = &r.fig18 {
        writeln!(
            md,
            "\nFig. 18 case with the paper's two-fault method: ideal sensors friction {}, coil short {}; \
            with sensor noise (maps and case) friction {}, coil short {}.\n",
            iv(&f.identification.g1),
            iv(&f.identification.g2),
            iv(&n.fig18.g1),
            iv(&n.fig18.g2)
        )?;
    }
    Ok(())
}
