//! `Trace`: named columns sampled on one time grid, with CSV write and a checked CSV read
//! (the format of recorded signals and command tables).

use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::signals::TIME;

#[derive(Debug, Error)]
pub enum SignalError {
    #[error("cannot read CSV file {path}: {msg}")]
    Io { path: String, msg: String },
    #[error("CSV file {path} has no column `{column}` (columns found: {found})")]
    MissingColumn { path: String, column: String, found: String },
    #[error("CSV file {path}, line {line}, column `{column}`: `{value}` is not a number")]
    NotNumeric { path: String, line: usize, column: String, value: String },
    #[error("CSV file {path}, line {line}: expected {expected} fields, found {found}")]
    Ragged { path: String, line: usize, expected: usize, found: usize },
    #[error("CSV file {path}: {msg}")]
    BadTime { path: String, msg: String },
}

/// Named columns sampled on one time grid.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Trace {
    pub time: Vec<f64>,
    pub names: Vec<String>,
    pub columns: Vec<Vec<f64>>,
}

impl Trace {
    pub fn new(names: &[String]) -> Trace {
        Trace { time: Vec::new(), names: names.to_vec(), columns: vec![Vec::new(); names.len()] }
    }

    pub fn with_capacity(names: &[String], n: usize) -> Trace {
        Trace { time: Vec::with_capacity(n), names: names.to_vec(), columns: vec![Vec::with_capacity(n); names.len()] }
    }

    pub fn push(&mut self, t: f64, row: &[f64]) {
        self.time.push(t);
        for (c, v) in self.columns.iter_mut().zip(row) {
            c.push(*v);
        }
    }

    pub fn len(&self) -> usize {
        self.time.len()
    }

    pub fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    pub fn get(&self, name: &str) -> Option<&[f64]> {
        self.names.iter().position(|n| n == name).map(|i| self.columns[i].as_slice())
    }

    /// Time step of a uniform grid (mean of the differences).
    pub fn dt(&self) -> f64 {
        if self.time.len() < 2 {
            return f64::NAN;
        }
        (self.time[self.time.len() - 1] - self.time[0]) / (self.time.len() - 1) as f64
    }

    pub fn write_csv(&self, path: &Path) -> anyhow::Result<()> {
        let mut w =
            csv::Writer::from_path(path).map_err(|e| anyhow::anyhow!("cannot write {}: {e}", path.display()))?;
        let mut header = vec![TIME.to_string()];
        header.extend(self.names.iter().cloned());
        w.write_record(&header)?;
        for (k, t) in self.time.iter().enumerate() {
            let mut rec = vec![format!("{t:.9}")];
            rec.extend(self.columns.iter().map(|c| format!("{:.9e}", c[k])));
            w.write_record(&rec)?;
        }
        w.flush()?;
        Ok(())
    }

    /// Read a CSV with a `time` column and at least the `required` columns (all numeric).
    /// Other columns are kept if numeric; a non-numeric value in a required column is an error.
    pub fn read_csv(path: &Path, required: &[&str]) -> Result<Trace, SignalError> {
        let p = path.display().to_string();
        let mut r = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .flexible(true)
            .from_path(path)
            .map_err(|e| SignalError::Io { path: p.clone(), msg: e.to_string() })?;
        let headers: Vec<String> = r
            .headers()
            .map_err(|e| SignalError::Io { path: p.clone(), msg: e.to_string() })?
            .iter()
            .map(|s| s.to_string())
            .collect();
        let found = headers.join(", ");
        let find = |name: &str| -> Result<usize, SignalError> {
            headers.iter().position(|h| h == name).ok_or_else(|| SignalError::MissingColumn {
                path: p.clone(),
                column: name.into(),
                found: found.clone(),
            })
        };
        let ti = find(TIME)?;
        let mut idx = Vec::new();
        for name in required {
            idx.push((name.to_string(), find(name)?));
        }
        let mut trace = Trace::new(&idx.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>());
        for (line0, rec) in r.records().enumerate() {
            let line = line0 + 2;
            let rec = rec.map_err(|e| SignalError::Io { path: p.clone(), msg: e.to_string() })?;
            if rec.len() != headers.len() {
                return Err(SignalError::Ragged { path: p.clone(), line, expected: headers.len(), found: rec.len() });
            }
            let parse = |i: usize, col: &str| -> Result<f64, SignalError> {
                let s = &rec[i];
                s.parse::<f64>().ok().filter(|v| v.is_finite()).ok_or_else(|| SignalError::NotNumeric {
                    path: p.clone(),
                    line,
                    column: col.into(),
                    value: s.into(),
                })
            };
            let t = parse(ti, TIME)?;
            let row: Vec<f64> = idx.iter().map(|(n, i)| parse(*i, n)).collect::<Result<_, _>>()?;
            trace.push(t, &row);
        }
        if trace.len() < 2 {
            return Err(SignalError::BadTime { path: p, msg: "fewer than 2 data rows".into() });
        }
        if trace.time.windows(2).any(|w| w[1] <= w[0]) {
            return Err(SignalError::BadTime { path: p, msg: "the time column is not strictly increasing".into() });
        }
        Ok(trace)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::signals::{MOTOR_TORQUE, USER_POSITION};

    #[test]
    fn csv_round_trip_and_errors() {
        let dir = tempfile::tempdir().unwrap();
        let mut tr = Trace::new(&[USER_POSITION.to_string()]);
        for k in 0..5 {
            tr.push(k as f64 * 0.1, &[k as f64]);
        }
        let p = dir.path().join("a.csv");
        tr.write_csv(&p).unwrap();
        let back = Trace::read_csv(&p, &[USER_POSITION]).unwrap();
        assert_eq!(back.get(USER_POSITION).unwrap(), &[0.0, 1.0, 2.0, 3.0, 4.0]);

        let e = Trace::read_csv(&p, &[MOTOR_TORQUE]).unwrap_err().to_string();
        assert!(e.contains("motor.torque") && e.contains("columns found"), "{e}");

        let q = dir.path().join("b.csv");
        std::fs::write(&q, "time,user.position\n0,1\n0.1,abc\n").unwrap();
        let e = Trace::read_csv(&q, &[USER_POSITION]).unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains("abc"), "{e}");

        let e = Trace::read_csv(&dir.path().join("none.csv"), &[]).unwrap_err().to_string();
        assert!(e.contains("cannot read"), "{e}");
    }
}
